//! The simulated receiver as a state machine, without I/O: commands in, response bytes out; requested
//! logs out in time order. `packmap simulate` runs it with the scenario's set-up commands to write
//! `stream.gps`; `packmap simulate --serve` runs it behind a pseudo-terminal (`serve.rs`).

pub(crate) mod command;
pub mod logs;
mod mil;

use std::collections::{BTreeMap, BTreeSet};

use packmap_drivers::novatel::EncodeError;
use packmap_drivers::novatel::command::{LogFormat, LogMessage};

use self::command::{Rejection, Request, Trigger};
use self::logs::{Emission, LogFactory, LogKind, OutputFormat};
use super::survey::{GpsSeconds, Survey};

/// A requested log and its remaining frames.
struct Active {
    frames: Vec<Emission>,
    next: usize,
}

pub(crate) struct FakeReceiver<'a> {
    factory: LogFactory<'a>,
    prompt: String,
    active: BTreeMap<(LogKind, bool), Active>,
    /// Commands containing any of these (upper case) are rejected: a fault for tests.
    error_on: Vec<String>,
    /// A MiLLennium (`receiver.family = "oem3"`): its command forms and logs (`mil.rs`).
    oem3: bool,
    /// OEM3: the ports whose command errors are reported (MESSAGES ON).
    messages_on: BTreeSet<String>,
}

/// What a command produced: the response bytes, then frames of once-only logs.
pub struct Answer {
    pub(crate) bytes: Vec<u8>,
    pub accepted: bool,
}

impl<'a> FakeReceiver<'a> {
    pub(crate) fn new(survey: &'a Survey) -> FakeReceiver<'a> {
        let mut error_on: Vec<String> = survey
            .scenario
            .receiver
            .reject_commands
            .iter()
            .map(|p| p.to_ascii_uppercase())
            .collect();
        error_on.retain(|p| !p.is_empty());
        let r = &survey.scenario.receiver;
        let oem3 = r.family == "oem3";
        FakeReceiver {
            factory: LogFactory::new(survey),
            prompt: if oem3 {
                FakeReceiver::mil_prompt(&r.port)
            } else {
                format!("[{}]", r.port)
            },
            active: BTreeMap::new(),
            error_on,
            oem3,
            messages_on: mil::messages_default(),
        }
    }

    pub(crate) fn survey(&self) -> &Survey {
        self.factory.survey
    }

    /// Adds a command pattern to reject (`--fault error-on=PAT`).
    pub(crate) fn reject_commands_containing(&mut self, pattern: &str) {
        self.error_on.push(pattern.to_ascii_uppercase());
    }

    fn reply(&self, result: Result<(), Rejection>) -> Vec<u8> {
        // The real OEM7 form (novatel.md §4.3, `oem7_bestpos.gps`): CR LF, the response, CR LF, prompt.
        match result {
            Ok(()) => format!("\r\n<OK\r\n{}", self.prompt).into_bytes(),
            Err(Rejection(text)) => format!("\r\n<ERROR:{text}\r\n{}", self.prompt).into_bytes(),
        }
    }

    /// Handles one command line received at scenario time `now`.
    pub(crate) fn command(&mut self, line: &str, now: GpsSeconds) -> Result<Answer, EncodeError> {
        if self.oem3 {
            return self.mil_command(line, now);
        }
        let upper = line.trim().to_ascii_uppercase();
        if !upper.is_empty() && self.error_on.iter().any(|p| upper.contains(p.as_str())) {
            return Ok(Answer {
                bytes: self.reply(Err(Rejection("Invalid Message. Field = 2".into()))),
                accepted: false,
            });
        }
        let request = match command::parse(line) {
            Ok(r) => r,
            Err(e) => {
                return Ok(Answer {
                    bytes: self.reply(Err(e)),
                    accepted: false,
                });
            }
        };
        let mut immediate = Vec::new();
        let result = match request {
            Request::Empty => {
                return Ok(Answer {
                    bytes: format!("\r\n{}", self.prompt).into_bytes(),
                    accepted: true,
                });
            }
            Request::Configure { .. } => Ok(()),
            Request::UnlogAll { .. } => {
                self.active.clear();
                Ok(())
            }
            Request::Unlog { name, .. } => match self.resolve(&name) {
                Ok(Some((kind, _))) => {
                    self.active.retain(|(k, _), _| *k != kind);
                    Ok(())
                }
                Ok(None) => Ok(()),
                Err(e) => Err(e),
            },
            Request::Log { name, trigger, .. } => match self.resolve(&name) {
                Err(e) => Err(e),
                // Known to the receiver, but the simulation has no data for it (RAWEPHEM: no
                // ephemerides in a synthetic sky): accepted, never output.
                Ok(None) => Ok(()),
                Ok(Some((kind, format))) => {
                    self.activate(kind, format, trigger, now, &mut immediate)?;
                    Ok(())
                }
            },
        };
        let accepted = result.is_ok();
        let mut bytes = self.reply(result);
        for e in immediate {
            bytes.extend_from_slice(&e.bytes);
        }
        Ok(Answer { bytes, accepted })
    }

    /// The kind and format of a log name; `Ok(None)` for logs accepted without data.
    fn resolve(&self, name: &str) -> Result<Option<(LogKind, OutputFormat)>, Rejection> {
        let s = &self.factory.survey.scenario;
        let unknown = || Rejection("Invalid Message ID".into());
        let message = LogMessage::from_name(name).ok_or_else(unknown)?;
        if s.receiver
            .unknown_logs
            .iter()
            .any(|u| u.eq_ignore_ascii_case(message.name()))
        {
            return Err(unknown());
        }
        // MARK1TIME exists from OEM7 on; OEM4–OEM6 log mark 1 as MARKTIME (novatel.md §4.4 #13).
        if message.name() == "MARK1TIME" && s.receiver.family != "oem7" {
            return Err(unknown());
        }
        let format = match message.format() {
            LogFormat::Binary => OutputFormat::Binary,
            LogFormat::Ascii => OutputFormat::Ascii,
            LogFormat::Abbreviated => return Ok(None),
        };
        // The drivers write ASCII forms for the logs of novatel.md §5.2 only; other A logs are
        // accepted without data, like the logs the simulation has nothing for.
        Ok(LogKind::of_id(message.id())
            .filter(|k| format == OutputFormat::Binary || k.has_ascii_form())
            .map(|k| (k, format)))
    }

    fn activate(
        &mut self,
        kind: LogKind,
        format: OutputFormat,
        trigger: Trigger,
        now: GpsSeconds,
        immediate: &mut Vec<Emission>,
    ) -> Result<(), EncodeError> {
        let key = (kind, format == OutputFormat::Ascii);
        self.active.remove(&key);
        if kind.state() {
            // A state that never changes: ONCE and ONCHANGED both give one frame now.
            immediate.extend(self.factory.emissions(kind, format, 1.0, now)?);
            return Ok(());
        }
        let period = match trigger {
            Trigger::OnTime(p) => p,
            _ => 1.0,
        };
        let mut frames: Vec<Emission> = self
            .factory
            .emissions(kind, format, period, now)?
            .into_iter()
            .filter(|e| e.time >= now)
            .collect();
        if matches!(trigger, Trigger::Once | Trigger::OnNext) {
            frames.truncate(1);
        }
        self.active.insert(key, Active { frames, next: 0 });
        Ok(())
    }

    /// Every requested log has sent its last frame: the scenario is over, the line idles.
    pub(crate) fn scenario_over(&self) -> bool {
        !self.active.is_empty() && self.next_due().is_none()
    }

    /// Time of the next frame of any requested log.
    pub(crate) fn next_due(&self) -> Option<GpsSeconds> {
        self.active
            .values()
            .filter_map(|a| a.frames.get(a.next))
            .map(|e| e.time)
            .min_by(f64::total_cmp)
    }

    /// Every frame due at or before `t`, in time order (ties in log order).
    pub(crate) fn take_until(&mut self, t: GpsSeconds) -> Vec<Emission> {
        let mut out = Vec::new();
        loop {
            let next = self
                .active
                .iter()
                .filter_map(|(k, a)| a.frames.get(a.next).map(|e| (*k, e.time)))
                .filter(|(_, time)| *time <= t)
                .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
            let Some((key, _)) = next else { break };
            if let Some(a) = self.active.get_mut(&key) {
                out.push(a.frames[a.next].clone());
                a.next += 1;
            }
        }
        out
    }
}

/// `stream.gps`: the scenario's set-up commands answered at the start, then every requested log to the
/// end of the scenario, as the receiver would have sent them down its port.
pub(crate) fn stream_bytes(survey: &Survey) -> Result<Vec<u8>, EncodeError> {
    let mut rx = FakeReceiver::new(survey);
    let mut out = Vec::new();
    for line in &survey.scenario.receiver.setup_commands {
        out.extend_from_slice(&rx.command(line, survey.start)?.bytes);
    }
    for e in rx.take_until(survey.end + 1.0) {
        out.extend_from_slice(&e.bytes);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::scenario::Scenario;

    fn survey() -> Survey {
        Survey::generate(&Scenario::demo().expect("demo")).expect("survey")
    }

    #[test]
    fn answers_and_rejections() {
        let v = survey();
        let mut rx = FakeReceiver::new(&v);
        let ok = rx
            .command("LOG COM1 BESTPOSB ONTIME 1", v.start)
            .expect("encode");
        assert!(ok.accepted);
        assert_eq!(ok.bytes, b"\r\n<OK\r\n[COM1]");
        let bad = rx
            .command("LOG COM1 NOSUCHLOGB ONTIME 1", v.start)
            .expect("encode");
        assert_eq!(bad.bytes, b"\r\n<ERROR:Invalid Message ID\r\n[COM1]");
        let unknown = rx
            .command("LOG COM1 GALINAVEPHEMERISB ONNEW", v.start)
            .expect("encode");
        assert!(!unknown.accepted);
        let trig = rx
            .command("LOG COM1 TIMEB SOMETIMES", v.start)
            .expect("encode");
        assert_eq!(
            trig.bytes,
            b"\r\n<ERROR:Invalid Message. Field = 3\r\n[COM1]"
        );
        let version = rx
            .command("LOG COM1 VERSIONB ONCE", v.start)
            .expect("encode");
        assert!(version.bytes.len() > 13 + 28 + 108);
        assert_eq!(&version.bytes[13..16], &[0xAA, 0x44, 0x12]);
    }

    #[test]
    fn logs_come_in_time_order_and_stop() {
        let v = survey();
        let mut rx = FakeReceiver::new(&v);
        rx.command("LOG COM1 BESTPOSB ONTIME 1", v.start)
            .expect("encode");
        rx.command("LOG COM1 PASSCOM2B ONCHANGED", v.start)
            .expect("encode");
        rx.command("LOG COM1 MARK1TIMEB ONNEW", v.start)
            .expect("encode");
        let all = rx.take_until(v.end + 1.0);
        assert!(all.windows(2).all(|w| w[0].time <= w[1].time));
        let marks = all
            .iter()
            .filter(|e| e.kind == LogKind::MarkTime(1130))
            .count();
        assert_eq!(marks, v.exposures.len());
        assert!(rx.next_due().is_none());
        rx.command("UNLOGALL COM1 TRUE", v.end).expect("encode");
        assert!(rx.take_until(f64::MAX).is_empty());
    }

    #[test]
    fn every_supported_request_encodes_in_both_forms() {
        let v = survey();
        let mut rx = FakeReceiver::new(&v);
        let names = [
            "VERSION",
            "RXSTATUS",
            "TIME",
            "BESTPOS",
            "RANGECMP",
            "IONUTC",
            "MARKTIME",
            "MARK1TIME",
            "MARKPOS",
            "PASSCOM1",
            "PASSCOM2",
            "PASSCOM3",
            "RAWEPHEM",
            "RANGE",
            "GPSEPHEM",
            "BESTXYZ",
        ];
        for name in names {
            for suffix in ["A", "B", ""] {
                for trigger in ["ONCE", "ONNEW", "ONCHANGED", "ONTIME 0.5"] {
                    let line = format!("LOG COM1 {name}{suffix} {trigger}");
                    let answer = rx
                        .command(&line, v.fine_from)
                        .unwrap_or_else(|e| panic!("{line}: {e}"));
                    assert!(answer.accepted, "{line}");
                }
            }
        }
        let frames = rx.take_until(v.end + 1.0);
        assert!(frames.iter().any(|e| e.bytes.starts_with(b"#BESTPOSA,")));
        assert!(
            frames
                .iter()
                .any(|e| e.bytes.starts_with(&[0xAA, 0x44, 0x12]))
        );
    }

    #[test]
    fn oem4_has_no_mark1time() {
        let mut s = Scenario::demo().expect("demo");
        s.receiver.family = "oem6".into();
        let v = Survey::generate(&s).expect("survey");
        let mut rx = FakeReceiver::new(&v);
        assert!(
            !rx.command("LOG COM1 MARK1TIMEB ONNEW", v.start)
                .expect("e")
                .accepted
        );
        assert!(
            rx.command("LOG COM1 MARKTIMEB ONNEW", v.start)
                .expect("e")
                .accepted
        );
    }

    fn oem3_survey() -> Survey {
        let text = include_str!("../../../config/scenarios/demo-oem3.toml");
        Survey::generate(&Scenario::parse(text, "demo-oem3.toml").expect("scenario"))
            .expect("survey")
    }

    #[test]
    fn a_millennium_answers_with_its_prompt_and_its_error_text() {
        let v = oem3_survey();
        let mut rx = FakeReceiver::new(&v);
        let ok = rx.command("LOG COM1 RGEB ONTIME 1", v.start).expect("e");
        assert!(ok.accepted);
        assert_eq!(ok.bytes, b"Com1>\r\n");
        let bad = rx.command("LOG COM1 NOSUCHB ONNEW", v.start).expect("e");
        assert!(!bad.accepted);
        assert_eq!(bad.bytes, b"Invalid Datatype\r\nCom1>\r\n");
        // OEM4+ spellings are not MiLLennium commands.
        let oem7 = rx
            .command("SERIALCONFIG COM2 9600 N 8 1 N OFF", v.start)
            .expect("e");
        assert_eq!(oem7.bytes, b"Invalid Command Name\r\nCom1>\r\n");
        let version = rx.command("VERSION", v.start).expect("e");
        assert!(version.accepted);
        assert!(version.bytes.starts_with(b"MILLEN-STD "));
        assert!(version.bytes.ends_with(b"\r\nCom1>\r\n"));
        // MESSAGES OFF on the command port: errors are no longer reported (novatel.md §6.1).
        rx.command("MESSAGES COM1 OFF", v.start).expect("e");
        let silent = rx.command("LOG COM1 NOSUCHB ONNEW", v.start).expect("e");
        assert!(!silent.accepted);
        assert_eq!(silent.bytes, b"Com1>\r\n");
        // Logs the simulation has no data for are accepted and never sent.
        assert!(
            rx.command("LOG COM1 REPB ONNEW", v.start)
                .expect("e")
                .accepted
        );
        assert!(
            rx.command("LOG COM1 POSA ONTIME 1", v.start)
                .expect("e")
                .accepted
        );
    }

    #[test]
    fn a_millennium_sends_its_logs_in_oem3_frames_with_the_week_modulo_1024() {
        use packmap_drivers::novatel::oem3::Oem3MarkTime;
        let v = oem3_survey();
        let mut rx = FakeReceiver::new(&v);
        rx.command("LOG COM1 MKTB ONNEW", v.start).expect("e");
        let marks = rx.take_until(v.end + 1.0);
        assert_eq!(marks.len(), v.exposures.len());
        for (m, e) in marks.iter().zip(&v.exposures) {
            assert_eq!(&m.bytes[..3], &[0xAA, 0x44, 0x11]);
            assert_eq!(m.bytes.iter().fold(0u8, |a, b| a ^ b), 0, "XOR checksum");
            let body = Oem3MarkTime::decode(&m.bytes[12..]).expect("MKTB");
            let (week, seconds) = crate::sim::survey::week_seconds(e.mark_time);
            assert_eq!(body.week as u32, week % 1024);
            // 49 ns ticks on the receiver clock; GPS = seconds − offset.
            let ticks = body.seconds / 49e-9;
            assert!((ticks - ticks.round()).abs() < 1e-3, "{ticks}");
            assert!((body.gps_seconds() - seconds).abs() <= 24.5e-9 + 1e-9);
        }
    }

    #[test]
    fn oem3_stream_is_deterministic() {
        let a = stream_bytes(&oem3_survey()).expect("a");
        let b = stream_bytes(&oem3_survey()).expect("b");
        assert_eq!(a, b);
        assert!(a.len() > 100_000, "{}", a.len());
    }

    #[test]
    fn stream_is_deterministic() {
        let v = survey();
        let a = stream_bytes(&v).expect("a");
        let b = stream_bytes(&Survey::generate(&Scenario::demo().expect("demo")).expect("survey"))
            .expect("b");
        assert_eq!(a, b);
        assert!(a.len() > 100_000, "{}", a.len());
    }
}
