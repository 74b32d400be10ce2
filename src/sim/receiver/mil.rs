//! The fake receiver as a MiLLennium (OEM3) answers commands (novatel.md §6.1, §6.4; MiLLennium
//! Command Descriptions Manual OM-20000053 §2): no `<OK`; a valid command is acknowledged by the port
//! prompt (`Com1>` and CR LF, as in `oem3_20090410.gps`), an error by its message line before the
//! prompt, shown only while MESSAGES is ON for that port; VERSION answers in text before the prompt.
//!
//! The error texts are the manual's where it lists one ("Argument Must Be Numeric", "Argument Must Be
//! Hexadecimal (0-9,A-F) Pairs"); for an unknown command or log name the manual's exact wording is not
//! at hand, so those texts are this simulator's [?]. The daemon shows whatever text comes, verbatim.

use std::collections::BTreeSet;

use packmap_drivers::novatel::EncodeError;
use packmap_drivers::novatel::names::oem3_message_id;

use super::command::{self, Rejection, Request, tokens};
use super::logs::{OutputFormat, kind_of_oem3_id};
use super::{Answer, FakeReceiver};
use crate::sim::survey::GpsSeconds;

/// A MiLLennium command, parsed.
#[derive(Debug, Clone, PartialEq)]
enum MilRequest {
    /// LOG, UNLOG, UNLOGALL and the configuration commands that change nothing simulated.
    Common(Request),
    Messages {
        port: String,
        on: bool,
    },
    Version,
}

const NUMERIC: &str = "Argument Must Be Numeric";
const HEX_PAIRS: &str = "Argument Must Be Hexadecimal (0-9,A-F) Pairs";
/// [?] wording (module comment).
const BAD_COMMAND: &str = "Invalid Command Name";
const BAD_OPTION: &str = "Invalid Command Option";
const BAD_LOG: &str = "Invalid Datatype";

fn reject(text: &str) -> Rejection {
    Rejection(text.to_string())
}

fn mil_port(t: Option<&String>) -> Result<String, Rejection> {
    match t.map(String::as_str) {
        Some(p @ ("COM1" | "COM2")) => Ok(p.to_string()),
        _ => Err(reject(BAD_OPTION)),
    }
}

/// `COMn bps,parity,databits,stopbits,handshake,echo,FIFO` (novatel.md §6.4).
fn com_settings(t: &[String]) -> Result<(), Rejection> {
    const RATES: [u32; 10] = [
        300, 600, 1200, 2400, 4800, 9600, 19_200, 38_400, 57_600, 115_200,
    ];
    let Some(bps) = t.get(1) else {
        return Err(reject(BAD_OPTION));
    };
    let bps: u32 = bps.parse().map_err(|_| reject(NUMERIC))?;
    if !RATES.contains(&bps) {
        return Err(reject(BAD_OPTION));
    }
    let allowed: [&[&str]; 6] = [
        &["N", "O", "E"],
        &["7", "8"],
        &["1", "2"],
        &["N", "XON", "CTS"],
        &["ON", "OFF"],
        &["ON", "OFF"],
    ];
    for (value, choices) in t.iter().skip(2).zip(allowed) {
        if !choices.contains(&value.as_str()) {
            return Err(reject(BAD_OPTION));
        }
    }
    if t.len() > 8 {
        return Err(reject(BAD_OPTION));
    }
    Ok(())
}

fn parse(line: &str) -> Result<MilRequest, Rejection> {
    let upper = line.trim().to_ascii_uppercase();
    let t = tokens(&upper);
    let Some(word) = t.first() else {
        return Ok(MilRequest::Common(Request::Empty));
    };
    let configure = || {
        MilRequest::Common(Request::Configure {
            command: word.clone(),
        })
    };
    match word.as_str() {
        "LOG" | "UNLOG" | "UNLOGALL" => command::parse(&upper)
            .map(MilRequest::Common)
            .map_err(|_| reject(BAD_OPTION)),
        "COM1" | "COM2" => com_settings(&t).map(|()| configure()),
        "ACCEPT" => {
            mil_port(t.get(1))?;
            match t.get(2).map(String::as_str) {
                Some("NONE" | "COMMANDS" | "RTCM" | "RTCA" | "RTCMA" | "RTCAA" | "CMR") => {
                    Ok(configure())
                }
                _ => Err(reject(BAD_OPTION)),
            }
        }
        "MESSAGES" => {
            let port = mil_port(t.get(1))?;
            match t.get(2).map(String::as_str) {
                Some("ON") => Ok(MilRequest::Messages { port, on: true }),
                Some("OFF") => Ok(MilRequest::Messages { port, on: false }),
                _ => Err(reject(BAD_OPTION)),
            }
        }
        "SEND" => {
            mil_port(t.get(1))?;
            t.get(2)
                .map(|_| configure())
                .ok_or_else(|| reject(BAD_OPTION))
        }
        "SENDHEX" => {
            mil_port(t.get(1))?;
            let hex: String = t.iter().skip(2).flat_map(|p| p.chars()).collect();
            let pairs = !hex.is_empty() && hex.len() % 2 == 0;
            if pairs && hex.chars().all(|c| c.is_ascii_hexdigit()) {
                Ok(configure())
            } else {
                Err(reject(HEX_PAIRS))
            }
        }
        "VERSION" => Ok(MilRequest::Version),
        "SAVECONFIG" | "RESET" | "FRESET" | "FIX" | "ECUTOFF" | "DATUM" | "ANTENNAPOWER"
        | "CLOCKADJUST" | "DYNAMICS" => Ok(configure()),
        _ => Err(reject(BAD_COMMAND)),
    }
}

impl FakeReceiver<'_> {
    /// The MiLLennium's prompt for its command port: `Com1>` (the capture's spelling, §6.1).
    pub(super) fn mil_prompt(port: &str) -> String {
        let digit = port.trim_start_matches(|c: char| !c.is_ascii_digit());
        format!("Com{digit}>")
    }

    fn mil_reply(&self, result: Result<(), Rejection>) -> Vec<u8> {
        let port = self.survey().scenario.receiver.port.to_ascii_uppercase();
        match result {
            Err(Rejection(text)) if self.messages_on.contains(&port) => {
                format!("{text}\r\n{}\r\n", self.prompt).into_bytes()
            }
            _ => format!("{}\r\n", self.prompt).into_bytes(),
        }
    }

    /// The version line VERSION prints before the prompt (the scenario's receiver identity).
    fn mil_version(&self) -> String {
        let r = &self.survey().scenario.receiver;
        format!(
            "{} {} HW {} SW {} {}",
            r.model, r.psn, r.hw_version, r.sw_version, r.compile_date
        )
    }

    /// Handles one MiLLennium command line received at scenario time `now`.
    pub(super) fn mil_command(
        &mut self,
        line: &str,
        now: GpsSeconds,
    ) -> Result<Answer, EncodeError> {
        let upper = line.trim().to_ascii_uppercase();
        if !upper.is_empty() && self.error_on.iter().any(|p| upper.contains(p.as_str())) {
            return Ok(Answer {
                bytes: self.mil_reply(Err(reject(BAD_OPTION))),
                accepted: false,
            });
        }
        let mut immediate = Vec::new();
        let result = match parse(line) {
            Err(e) => Err(e),
            Ok(MilRequest::Version) => {
                let mut bytes = format!("{}\r\n", self.mil_version()).into_bytes();
                bytes.extend(self.mil_reply(Ok(())));
                return Ok(Answer {
                    bytes,
                    accepted: true,
                });
            }
            Ok(MilRequest::Messages { port, on }) => {
                if on {
                    self.messages_on.insert(port);
                } else {
                    self.messages_on.remove(&port);
                }
                Ok(())
            }
            Ok(MilRequest::Common(request)) => self.mil_common(request, now, &mut immediate)?,
        };
        let accepted = result.is_ok();
        let mut bytes = self.mil_reply(result);
        for e in immediate {
            bytes.extend_from_slice(&e.bytes);
        }
        Ok(Answer { bytes, accepted })
    }

    fn mil_common(
        &mut self,
        request: Request,
        now: GpsSeconds,
        immediate: &mut Vec<super::logs::Emission>,
    ) -> Result<Result<(), Rejection>, EncodeError> {
        Ok(match request {
            Request::Empty | Request::Configure { .. } => Ok(()),
            Request::UnlogAll { .. } => {
                self.active.clear();
                Ok(())
            }
            Request::Unlog { name, .. } => match self.resolve_oem3(&name) {
                Ok(Some(kind)) => {
                    self.active.retain(|(k, _), _| *k != kind);
                    Ok(())
                }
                Ok(None) => Ok(()),
                Err(e) => Err(e),
            },
            Request::Log { name, trigger, .. } => match self.resolve_oem3(&name) {
                Err(e) => Err(e),
                Ok(None) => Ok(()),
                Ok(Some(kind)) => {
                    self.activate(kind, OutputFormat::Oem3, trigger, now, immediate)?;
                    Ok(())
                }
            },
        })
    }

    /// The kind of an OEM3 log name; `Ok(None)` for logs the receiver knows but the simulation has no
    /// data for (REPB, ALMB, …: no orbits in a synthetic sky) and for the ASCII forms, which are not
    /// simulated.
    fn resolve_oem3(&self, name: &str) -> Result<Option<super::logs::LogKind>, Rejection> {
        let s = &self.survey().scenario;
        if s.receiver
            .unknown_logs
            .iter()
            .any(|u| u.eq_ignore_ascii_case(name))
        {
            return Err(reject(BAD_LOG));
        }
        if let Some(id) = oem3_message_id(name) {
            return Ok(kind_of_oem3_id(id));
        }
        let ascii_of_known = name
            .strip_suffix('A')
            .is_some_and(|stem| oem3_message_id(&format!("{stem}B")).is_some());
        if ascii_of_known {
            return Ok(None);
        }
        Err(reject(BAD_LOG))
    }
}

/// Ports whose MESSAGES is ON at power-up: both (the manual's default).
pub(super) fn messages_default() -> BTreeSet<String> {
    ["COM1", "COM2"].into_iter().map(String::from).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_up_lines_of_novatel_md_6_4_parse() {
        for line in [
            "COM2 9600,N,8,1,N,OFF,ON",
            "ACCEPT COM2 NONE",
            "UNLOGALL",
            "LOG COM1 RGEB ONTIME 1",
            "LOG COM1 REPB ONNEW",
            "LOG COM1 MKTB ONNEW",
            "LOG COM1 COM2B ONCHANGED",
            "SENDHEX COM2 5339310D",
            "SEND COM2 S91",
            "com1 115200,n,8,1,n,off,on",
        ] {
            assert!(parse(line).is_ok(), "{line}");
        }
        assert_eq!(
            parse("MESSAGES COM2 OFF"),
            Ok(MilRequest::Messages {
                port: "COM2".into(),
                on: false
            })
        );
    }

    #[test]
    fn errors_carry_the_manual_texts() {
        assert_eq!(parse("COM2 fast,N,8,1"), Err(reject(NUMERIC)));
        assert_eq!(parse("SENDHEX COM2 5339310"), Err(reject(HEX_PAIRS)));
        assert_eq!(parse("SENDHEX COM2 XY"), Err(reject(HEX_PAIRS)));
        assert_eq!(parse("COM2 9601"), Err(reject(BAD_OPTION)));
        assert_eq!(parse("FROBNICATE"), Err(reject(BAD_COMMAND)));
        assert_eq!(parse("ACCEPT COM3 NONE"), Err(reject(BAD_OPTION)));
    }

    #[test]
    fn prompt_spelling() {
        assert_eq!(FakeReceiver::mil_prompt("COM1"), "Com1>");
        assert_eq!(FakeReceiver::mil_prompt("COM2"), "Com2>");
    }
}
