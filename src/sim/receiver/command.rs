//! The fake receiver's side of the command language: abbreviated ASCII commands as a NovAtel receiver
//! parses them (novatel.md §1.7, §4.1): space or comma separated, case-insensitive, CR or CR LF
//! terminated. Errors carry the receiver's numbering of the offending field (the command word is field
//! 0), as in `<ERROR:Invalid Message. Field = 2`.

/// What a log request asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Trigger {
    OnNew,
    OnChanged,
    OnTime(f64),
    OnNext,
    Once,
    OnMark,
}

/// A parsed command.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Request {
    /// `LOG [port] NAME[A|B] [trigger [period [offset [hold]]]]`.
    Log {
        port: Option<String>,
        /// Upper case, format suffix included (`BESTPOSB`).
        name: String,
        trigger: Trigger,
    },
    Unlog {
        port: Option<String>,
        name: String,
    },
    UnlogAll {
        port: Option<String>,
    },
    /// Accepted configuration commands that change nothing the simulator models.
    Configure {
        command: String,
    },
    /// A line with nothing on it (the daemon's first `\r\n`).
    Empty,
}

/// A rejection, with the text the receiver puts after `<ERROR:`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Rejection(pub(crate) String);

impl Rejection {
    fn field(n: usize) -> Rejection {
        Rejection(format!("Invalid Message. Field = {n}"))
    }
}

const PORTS: &[&str] = &[
    "COM1", "COM2", "COM3", "COM4", "USB1", "USB2", "USB3", "ICOM1", "ICOM2", "XCOM1", "XCOM2",
    "XCOM3", "AUX", "THISPORT", "ALL", "FILE", "ETH1",
];

fn is_port(t: &str) -> bool {
    PORTS.contains(&t)
}

/// Splits on spaces and commas; a double-quoted string is one token (SEND).
pub(super) fn tokens(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    for ch in line.chars() {
        match ch {
            '"' => {
                quoted = !quoted;
                cur.push(ch);
            }
            ' ' | ',' | '\t' if !quoted => {
                if !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                }
            }
            _ => cur.push(ch),
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

fn number(t: Option<&String>, field: usize) -> Result<Option<f64>, Rejection> {
    match t {
        None => Ok(None),
        Some(t) => t
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .map(Some)
            .ok_or(Rejection::field(field)),
    }
}

fn trigger(t: &str) -> Option<Trigger> {
    Some(match t {
        "ONNEW" => Trigger::OnNew,
        "ONCHANGED" => Trigger::OnChanged,
        "ONTIME" => Trigger::OnTime(1.0),
        "ONNEXT" => Trigger::OnNext,
        "ONCE" => Trigger::Once,
        "ONMARK" => Trigger::OnMark,
        _ => return None,
    })
}

/// Minimum field counts (after the command word) of the configuration commands the daemon sends
/// (novatel.md §4.1, §4.4), so that a truncated command is refused as a receiver would.
fn min_fields(command: &str) -> Option<usize> {
    Some(match command {
        "SERIALCONFIG" => 2,
        "COM" => 2,
        "INTERFACEMODE" => 2,
        "MARKCONTROL" => 2,
        "EVENTINCONTROL" => 2,
        "SEND" => 2,
        "SENDHEX" => 2,
        // SPAN (novatel.md §4.6): type and three values at least.
        "SETINSTRANSLATION" | "SETINSROTATION" => 4,
        "SAVECONFIG" | "RESET" | "FRESET" | "FIX" | "ECUTOFF" | "STATUSCONFIG" | "ASSIGNALL"
        | "ANTENNAPOWER" => 0,
        _ => return None,
    })
}

/// Parses one command line (terminator removed).
pub(crate) fn parse(line: &str) -> Result<Request, Rejection> {
    let upper = line.trim().to_ascii_uppercase();
    let t = tokens(&upper);
    let Some(command) = t.first() else {
        return Ok(Request::Empty);
    };
    match command.as_str() {
        "LOG" => {
            let mut i = 1;
            let port = match t.get(i) {
                Some(p) if is_port(p) => {
                    i += 1;
                    Some(p.clone())
                }
                _ => None,
            };
            let name = t
                .get(i)
                .cloned()
                .ok_or_else(|| Rejection("Message Missing Field".into()))?;
            let name_field = i;
            if !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(Rejection::field(name_field));
            }
            i += 1;
            let mut trig = match t.get(i) {
                None => Trigger::OnNext,
                Some(w) => trigger(w).ok_or(Rejection::field(i))?,
            };
            if let Trigger::OnTime(_) = trig {
                let period = number(t.get(i + 1), i + 1)?.unwrap_or(1.0);
                if !(0.001..=3600.0).contains(&period) {
                    return Err(Rejection::field(i + 1));
                }
                trig = Trigger::OnTime(period);
            } else {
                number(t.get(i + 1), i + 1)?;
            }
            number(t.get(i + 2), i + 2)?;
            if let Some(hold) = t.get(i + 3) {
                if hold != "HOLD" && hold != "NOHOLD" {
                    return Err(Rejection::field(i + 3));
                }
            }
            if t.len() > i + 4 {
                return Err(Rejection::field(i + 4));
            }
            Ok(Request::Log {
                port,
                name,
                trigger: trig,
            })
        }
        "UNLOG" => {
            let (port, name) = match (t.get(1), t.get(2)) {
                (Some(p), Some(n)) if is_port(p) => (Some(p.clone()), n.clone()),
                (Some(n), None) => (None, n.clone()),
                (Some(_), Some(_)) => return Err(Rejection::field(1)),
                (None, _) => return Err(Rejection("Message Missing Field".into())),
            };
            Ok(Request::Unlog { port, name })
        }
        "UNLOGALL" => {
            let port = match t.get(1) {
                Some(p) if is_port(p) => Some(p.clone()),
                Some(p) if p == "TRUE" || p == "FALSE" => None,
                Some(_) => return Err(Rejection::field(1)),
                None => None,
            };
            if let Some(held) = t.get(2) {
                if held != "TRUE" && held != "FALSE" {
                    return Err(Rejection::field(2));
                }
            }
            Ok(Request::UnlogAll { port })
        }
        other => match min_fields(other) {
            Some(n) if t.len() - 1 < n => Err(Rejection("Message Missing Field".into())),
            Some(_) => {
                // Port-first commands name a serial port in field 1.
                let port_first = matches!(
                    other,
                    "SERIALCONFIG" | "COM" | "INTERFACEMODE" | "SEND" | "SENDHEX"
                );
                if port_first && !t.get(1).is_some_and(|p| is_port(p)) {
                    return Err(Rejection::field(1));
                }
                Ok(Request::Configure {
                    command: other.to_string(),
                })
            }
            None => Err(Rejection("Invalid Message ID".into())),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn daemon_set_up_lines_parse() {
        assert_eq!(
            parse("LOG COM1 BESTPOSB ONTIME 1"),
            Ok(Request::Log {
                port: Some("COM1".into()),
                name: "BESTPOSB".into(),
                trigger: Trigger::OnTime(1.0)
            })
        );
        assert_eq!(
            parse("log passcom2b onchanged"),
            Ok(Request::Log {
                port: None,
                name: "PASSCOM2B".into(),
                trigger: Trigger::OnChanged
            })
        );
        assert_eq!(
            parse("UNLOGALL COM1 TRUE"),
            Ok(Request::UnlogAll {
                port: Some("COM1".into())
            })
        );
        assert!(matches!(
            parse("SERIALCONFIG COM2 9600 N 8 1 N OFF"),
            Ok(Request::Configure { .. })
        ));
        assert!(matches!(
            parse("MARKCONTROL MARK1 ENABLE NEGATIVE 0 100"),
            Ok(Request::Configure { .. })
        ));
        assert!(matches!(
            parse("SEND COM2 \"S91, x\""),
            Ok(Request::Configure { .. })
        ));
        assert_eq!(parse("   "), Ok(Request::Empty));
    }

    #[test]
    fn rejections_name_the_field() {
        assert_eq!(
            parse("LOG COM1 BESTPOSB ONTIMEX 1"),
            Err(Rejection("Invalid Message. Field = 3".into()))
        );
        assert_eq!(
            parse("LOG COM1 BESTPOSB ONTIME x"),
            Err(Rejection("Invalid Message. Field = 4".into()))
        );
        assert_eq!(
            parse("LOG COM1"),
            Err(Rejection("Message Missing Field".into()))
        );
        assert_eq!(
            parse("FROBNICATE"),
            Err(Rejection("Invalid Message ID".into()))
        );
        assert_eq!(
            parse("INTERFACEMODE COM9 GENERIC NONE OFF"),
            Err(Rejection("Invalid Message. Field = 1".into()))
        );
        assert_eq!(
            parse("SERIALCONFIG COM2"),
            Err(Rejection("Message Missing Field".into()))
        );
    }
}
