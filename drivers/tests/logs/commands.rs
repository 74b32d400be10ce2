//! Command encoders against novatel.md §5.4 (EDIE `Commander` binary frames and ASCII forms) and the
//! abbreviated lines of §4.1 / §4.4 / §6.4.

use crate::codec_support::hex;
use packmap_drivers::novatel::command::{
    Command, LogFormat, LogMessage, Oem3AcceptMode, Oem3Command, Oem3Port,
};
use packmap_drivers::novatel::enums::{
    CommPort, Enable, EventInEnable, Handshake, Hold, InterfaceMode, LogTrigger, Mark, OnOff,
    Parity, Polarity, PortAddress,
};
use packmap_drivers::novatel::error::EncodeError;

fn log(name: &str, trigger: LogTrigger, period: Option<f64>) -> Command {
    Command::Log {
        port: Some(PortAddress::COM1),
        message: LogMessage::from_name(name).unwrap(),
        trigger,
        period,
        offset: None,
        hold: None,
    }
}

fn serialconfig() -> Command {
    Command::SerialConfig {
        port: CommPort::COM2,
        baud: 9600,
        parity: Parity::N,
        data_bits: 8,
        stop_bits: 1,
        handshake: Handshake::N,
        break_detection: OnOff::OFF,
    }
}

fn com() -> Command {
    Command::Com {
        port: CommPort::COM2,
        baud: 9600,
        parity: Parity::N,
        data_bits: 8,
        stop_bits: 1,
        handshake: Handshake::N,
        echo: OnOff::OFF,
        break_detection: OnOff::ON,
    }
}

fn interfacemode() -> Command {
    Command::InterfaceMode {
        port: CommPort::COM2,
        rx: InterfaceMode::GENERIC,
        tx: InterfaceMode::NONE,
        responses: OnOff::OFF,
    }
}

fn markcontrol(guard: u32) -> Command {
    Command::MarkControl {
        mark: Mark::MARK1,
        enable: Enable::ENABLE,
        polarity: Some(Polarity::NEGATIVE),
        time_bias_ns: Some(0),
        time_guard_ms: Some(guard),
    }
}

#[test]
fn binary_command_frames_match_section_5_4() {
    let cases: Vec<(Command, &str)> = vec![
        (
            log("PASSCOM2B", LogTrigger::ONCHANGED, None),
            "aa44121c010000c020000000000000000000000000000000b292000020000000ea00000001000000000000000000000000000000000000000000000018e62c1d",
        ),
        (
            log("MARK1TIMEB", LogTrigger::ONNEW, None),
            "aa44121c010000c020000000000000000000000000000000b2920000200000006a040000000000000000000000000000000000000000000000000000fa66b627",
        ),
        (
            log("MARKTIMEB", LogTrigger::ONNEW, None),
            "aa44121c010000c020000000000000000000000000000000b292000020000000e7000000000000000000000000000000000000000000000000000000be62c496",
        ),
        (
            log("BESTPOSB", LogTrigger::ONTIME, Some(1.0)),
            "aa44121c010000c020000000000000000000000000000000b2920000200000002a00000002000000000000000000f03f0000000000000000000000004de2a6bb",
        ),
        (
            interfacemode(),
            "aa44121c030000c010000000000000000000000000000000687a000002000000120000000000000000000000fee43253",
        ),
        (
            serialconfig(),
            "aa44121cde0400c01c000000000000000000000000000000e86b00000200000080250000000000000800000001000000000000000000000012ae5335",
        ),
        (
            com(),
            "aa44121c040000c020000000000000000000000000000000f65b00000200000080250000000000000800000001000000000000000000000001000000f7ab2560",
        ),
        (
            markcontrol(4),
            "aa44121c660200c01400000000000000000000000000000060db00000000000001000000000000000000000004000000b899d20e",
        ),
        (
            Command::UnlogAll {
                port: Some(PortAddress::COM1),
                held: Some(true),
            },
            "aa44121c260000c00800000000000000000000000000000029360000200000000100000086ed5470",
        ),
        (
            Command::UnlogAll {
                port: Some(PortAddress::THISPORT),
                held: Some(false),
            },
            "aa44121c260000c00800000000000000000000000000000029360000c00000000000000082af384b",
        ),
        (
            Command::UnlogAll {
                port: None,
                held: None,
            },
            "aa44121c260000c00800000000000000000000000000000029360000c00000000000000082af384b",
        ),
        (
            Command::SaveConfig,
            "aa44121c130000c0000000000000000000000000000000003da80000743bd325",
        ),
        (
            Command::Send {
                port: CommPort::COM2,
                text: "hello world".into(),
            },
            "aa44121cb10000c010000000000000000000000000000000e21900000200000068656c6c6f20776f726c64003e597bfa",
        ),
        (
            Command::SendHex {
                port: CommPort::COM2,
                bytes: vec![0x0d, 0x0a, 0x41, 0x42],
            },
            "aa44121cb20000c00c000000000000000000000000000000197e000002000000040000000d0a414294d243ee",
        ),
    ];
    for (command, expected) in cases {
        assert_eq!(command.to_binary().unwrap(), hex(expected), "{command:?}");
    }
}

#[test]
fn ascii_command_lines_match_section_5_4() {
    let cases: Vec<(Command, &str)> = vec![
        (
            log("PASSCOM2B", LogTrigger::ONCHANGED, None),
            "#LOGA,THISPORT,0,0.0,UNKNOWN,0,0.000,00000000,92b2,0;COM1,PASSCOM2B,ONCHANGED,0.000000,0.000000,NOHOLD*1860ee19",
        ),
        (
            interfacemode(),
            "#INTERFACEMODEA,THISPORT,0,0.0,UNKNOWN,0,0.000,00000000,7a68,0;COM2,GENERIC,NONE,OFF*0ffda18f",
        ),
        (
            serialconfig(),
            "#SERIALCONFIGA,THISPORT,0,0.0,UNKNOWN,0,0.000,00000000,6be8,0;COM2,9600,N,8,1,N,OFF*1adcbd8b",
        ),
        (
            markcontrol(4),
            "#MARKCONTROLA,THISPORT,0,0.0,UNKNOWN,0,0.000,00000000,db60,0;MARK1,ENABLE,NEGATIVE,0,4*aa1ac4b8",
        ),
        (
            Command::UnlogAll {
                port: None,
                held: Some(false),
            },
            "#UNLOGALLA,THISPORT,0,0.0,UNKNOWN,0,0.000,00000000,3629,0;THISPORT,FALSE*32d8cb10",
        ),
        (
            Command::SaveConfig,
            "#SAVECONFIGA,THISPORT,0,0.0,UNKNOWN,0,0.000,00000000,a83d,0*fc543efc",
        ),
    ];
    for (command, expected) in cases {
        assert_eq!(
            String::from_utf8(command.to_ascii().unwrap()).unwrap(),
            format!("{expected}\r\n")
        );
    }
}

#[test]
fn abbreviated_lines_of_the_setup_sequence() {
    // novatel.md §4.4, in order.
    let lines: Vec<(Command, &str)> = vec![
        (
            Command::UnlogAll {
                port: Some(PortAddress::COM1),
                held: Some(true),
            },
            "UNLOGALL COM1 TRUE",
        ),
        (
            Command::UnlogAll {
                port: Some(PortAddress::COM2),
                held: None,
            },
            "UNLOGALL COM2",
        ),
        (
            Command::UnlogAll {
                port: None,
                held: None,
            },
            "UNLOGALL",
        ),
        (
            log("VERSIONB", LogTrigger::ONCE, None),
            "LOG COM1 VERSIONB ONCE",
        ),
        (serialconfig(), "SERIALCONFIG COM2 9600 N 8 1 N OFF"),
        (com(), "COM COM2 9600 N 8 1 N OFF ON"),
        (interfacemode(), "INTERFACEMODE COM2 GENERIC NONE OFF"),
        (markcontrol(100), "MARKCONTROL MARK1 ENABLE NEGATIVE 0 100"),
        (
            Command::EventInControl {
                mark: Mark::MARK1,
                enable: EventInEnable::ENABLE,
                polarity: Some(Polarity::NEGATIVE),
                time_bias_ns: Some(0),
                time_guard_ms: Some(4),
            },
            "EVENTINCONTROL MARK1 ENABLE NEGATIVE 0 4",
        ),
        (
            Command::MarkControl {
                mark: Mark::MARK1,
                enable: Enable::ENABLE,
                polarity: None,
                time_bias_ns: None,
                time_guard_ms: None,
            },
            "MARKCONTROL MARK1 ENABLE",
        ),
        (
            log("RXSTATUSB", LogTrigger::ONCHANGED, None),
            "LOG COM1 RXSTATUSB ONCHANGED",
        ),
        (
            log("TIMEB", LogTrigger::ONTIME, Some(1.0)),
            "LOG COM1 TIMEB ONTIME 1",
        ),
        (
            log("RANGECMPB", LogTrigger::ONTIME, Some(0.5)),
            "LOG COM1 RANGECMPB ONTIME 0.5",
        ),
        (
            log("MARK1TIMEB", LogTrigger::ONNEW, None),
            "LOG COM1 MARK1TIMEB ONNEW",
        ),
        (
            log("PASSCOM2B", LogTrigger::ONCHANGED, None),
            "LOG COM1 PASSCOM2B ONCHANGED",
        ),
        (
            Command::Log {
                port: Some(PortAddress::COM1),
                message: LogMessage::new(42, LogFormat::Binary).unwrap(),
                trigger: LogTrigger::ONTIME,
                period: Some(1.0),
                offset: None,
                hold: Some(Hold::HOLD),
            },
            "LOG COM1 BESTPOSB ONTIME 1 0 HOLD",
        ),
        (
            Command::Log {
                port: None,
                message: LogMessage::from_name("bestposa").unwrap(),
                trigger: LogTrigger::ONCE,
                period: None,
                offset: None,
                hold: None,
            },
            "LOG BESTPOSA ONCE",
        ),
        (
            Command::Send {
                port: CommPort::COM2,
                text: "hello world".into(),
            },
            r#"SEND COM2 "hello world""#,
        ),
        (
            Command::SendHex {
                port: CommPort::COM2,
                bytes: vec![0x0d, 0x0a, 0x41, 0x42],
            },
            "SENDHEX COM2 4 0d0a4142",
        ),
        (Command::SaveConfig, "SAVECONFIG"),
        (Command::Reset { delay_s: None }, "RESET"),
    ];
    for (command, expected) in lines {
        assert_eq!(
            command.to_abbreviated_ascii().unwrap(),
            format!("{expected}\r\n")
        );
    }
}

#[test]
fn oem3_command_lines() {
    let lines: Vec<(Oem3Command, &str)> = vec![
        (
            Oem3Command::Com {
                port: Oem3Port::Com2,
                baud: 9600,
                parity: Parity::N,
                data_bits: 8,
                stop_bits: 1,
                handshake: Handshake::N,
                echo: OnOff::OFF,
                fifo: OnOff::ON,
            },
            "COM2 9600,N,8,1,N,OFF,ON",
        ),
        (
            Oem3Command::Accept {
                port: Oem3Port::Com2,
                mode: Oem3AcceptMode::None,
            },
            "ACCEPT COM2 NONE",
        ),
        (
            Oem3Command::Messages {
                port: Oem3Port::Com2,
                enabled: OnOff::OFF,
            },
            "MESSAGES COM2 OFF",
        ),
        (Oem3Command::UnlogAll, "UNLOGALL"),
        (
            Oem3Command::log(Oem3Port::Com1, "RGEB", LogTrigger::ONTIME, Some(1.0)).unwrap(),
            "LOG COM1 RGEB ONTIME 1",
        ),
        (
            Oem3Command::log(Oem3Port::Com1, "REPB", LogTrigger::ONNEW, None).unwrap(),
            "LOG COM1 REPB ONNEW",
        ),
        (
            Oem3Command::log(Oem3Port::Com1, "COM2B", LogTrigger::ONCHANGED, None).unwrap(),
            "LOG COM1 COM2B ONCHANGED",
        ),
        (
            Oem3Command::Send {
                port: Oem3Port::Com2,
                text: "h".into(),
            },
            "SEND COM2 h",
        ),
        (
            Oem3Command::SendHex {
                port: Oem3Port::Com2,
                bytes: vec![0x0d, 0x0a],
            },
            "SENDHEX COM2 0D0A",
        ),
    ];
    for (command, expected) in lines {
        assert_eq!(
            Command::Oem3(command).to_abbreviated_ascii().unwrap(),
            format!("{expected}\r\n")
        );
    }
    assert!(Oem3Command::log(Oem3Port::Com1, "BESTPOSB", LogTrigger::ONCE, None).is_none());
}

#[test]
fn port_enums_differ_as_the_trap_says() {
    // §1.4: COM2 is 0x40 as PortAddress but 2 as CommPort.
    assert_eq!(PortAddress::COM2.0, 0x40);
    assert_eq!(CommPort::COM2.0, 2);
    assert_eq!(
        PortAddress::from_name("SPECIAL_30"),
        Some(PortAddress(0xBE))
    );
    assert_eq!(PortAddress(0x21).to_string(), "COM1_1");
    assert_eq!(PortAddress(0x5A0).to_string(), "USB1");
    assert_eq!(PortAddress::USB1.header_byte(), 0xA0);
    assert_eq!(CommPort(99).to_string(), "UNKNOWN_99");
}

#[test]
fn invalid_commands_are_refused_with_reasons() {
    let quote = Command::Send {
        port: CommPort::COM2,
        text: "say \"hi\"".into(),
    };
    assert!(matches!(
        quote.to_abbreviated_ascii(),
        Err(EncodeError::Value { .. })
    ));
    let long = Command::Send {
        port: CommPort::COM2,
        text: "x".repeat(100),
    };
    assert!(matches!(long.to_binary(), Err(EncodeError::TooLong { .. })));
    let hex = Command::SendHex {
        port: CommPort::COM2,
        bytes: vec![0; 701],
    };
    assert!(matches!(
        hex.to_abbreviated_ascii(),
        Err(EncodeError::TooLong { .. })
    ));
    // No binary layout in the spec: refused rather than guessed.
    assert!(Command::Reset { delay_s: None }.to_binary().is_err());
    assert!(LogMessage::from_name("NOSUCHLOGB").is_none());
}

#[test]
fn send_text_pads_binary_string_to_four_with_at_least_one_nul() {
    for (text, body_len) in [("", 8), ("abc", 8), ("abcd", 12), ("hello world", 16)] {
        let frame = Command::Send {
            port: CommPort::COM2,
            text: text.into(),
        }
        .to_binary()
        .unwrap();
        assert_eq!(frame.len(), 28 + body_len + 4, "{text:?}");
        assert_eq!(frame[28 + 4 + text.len()], 0, "{text:?} NUL-terminated");
    }
}
