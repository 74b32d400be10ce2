//! Compass commands and their SENDHEX wrapping (attitude.md §1.6, §2.1 "Commands", §2.2).

use packmap_drivers::attitude::dmc_command::{DmcCommand, DmcCommandError};
use packmap_drivers::attitude::hmr_command::{
    HmrAxis, HmrCommand, HmrCommandError, HmrSentenceKind,
};
use packmap_drivers::attitude::send::{self, CompassPortAddress, SendError};
use packmap_drivers::novatel::command::{Command, Oem3Port};
use packmap_drivers::novatel::enums::CommPort;

#[test]
fn dmc_command_bytes() {
    let cases: [(DmcCommand, &[u8]); 15] = [
        (DmcCommand::HexCoding, b"S82\r"),
        (DmcCommand::ContinuousOutput, b"S91\r"),
        (DmcCommand::IntegrationTime(0x02), b"S402\r"),
        (DmcCommand::IntegrationDivisor(0x1A), b"S*41A\r"),
        (DmcCommand::Range(0x1900), b"S31900\r"),
        (
            DmcCommand::LineOfSightAxes {
                horizontal: 2,
                vertical: 3,
            },
            b"SLD23\r",
        ),
        (DmcCommand::Gimbal(true), b"S61\r"),
        (DmcCommand::Damping(0x04), b"S504\r"),
        (DmcCommand::Measure, b"M"),
        (DmcCommand::Status, b"I"),
        (DmcCommand::Reset, b"R"),
        (DmcCommand::EnterCompensation, b"S96\rX"),
        (DmcCommand::TakePoint, b"Q"),
        (DmcCommand::StoreParameters(5), b"S96\rs5\r"),
        (DmcCommand::RecallParameters(0), b"S96\rr0\r"),
    ];
    for (command, bytes) in cases {
        assert_eq!(command.to_bytes().unwrap(), bytes, "{command:?}");
    }
    assert_eq!(DmcCommand::Gimbal(false).to_bytes().unwrap(), b"S62\r");
}

#[test]
fn dmc_command_ranges() {
    assert_eq!(
        DmcCommand::IntegrationTime(0xF1).to_bytes(),
        Err(DmcCommandError::IntegrationTime(0xF1))
    );
    assert!(DmcCommand::IntegrationTime(0xF0).to_bytes().is_ok());
    assert_eq!(
        DmcCommand::Range(1).to_bytes(),
        Err(DmcCommandError::Range(1))
    );
    assert_eq!(
        DmcCommand::Range(0x8000).to_bytes(),
        Err(DmcCommandError::Range(0x8000))
    );
    assert!(DmcCommand::Range(0x7FFF).to_bytes().is_ok());
    for (h, v) in [(2, 2), (0, 3), (2, 7)] {
        let c = DmcCommand::LineOfSightAxes {
            horizontal: h,
            vertical: v,
        };
        assert_eq!(
            c.to_bytes(),
            Err(DmcCommandError::Axes {
                horizontal: h,
                vertical: v
            })
        );
    }
    assert_eq!(
        DmcCommand::StoreParameters(7).to_bytes(),
        Err(DmcCommandError::ParameterSet(7))
    );
}

#[test]
fn hmr_command_bytes() {
    // Checksums as printed in the HMR3000 guide (900240 Rev. B §4.4): #BA4H=2T*24, #BA4H=16T*11, #IC4?*01.
    assert_eq!(
        HmrCommand::Baud(1200).to_bytes().unwrap(),
        b"#BA4H=2T*24\r\n"
    );
    assert_eq!(
        HmrCommand::Baud(9600).to_bytes().unwrap(),
        b"#BA4H=16T*11\r\n"
    );
    assert_eq!(
        HmrCommand::Query {
            parameter: "IC4".into()
        }
        .to_bytes()
        .unwrap(),
        b"#IC4?*01\r\n"
    );
    assert_eq!(
        HmrCommand::Query {
            parameter: "BAA".into()
        }
        .to_bytes()
        .unwrap(),
        b"#BAA?*7D\r\n"
    );
    assert_eq!(
        HmrCommand::Query {
            parameter: "BB0".into()
        }
        .to_bytes()
        .unwrap(),
        b"#BB0?*0F\r\n"
    );
    let rate = HmrCommand::SentenceRate {
        sentence: HmrSentenceKind::Hpr,
        index: 3,
    };
    assert_eq!(rate.to_bytes().unwrap(), b"#BAD=3*49\r\n");
    let iron = HmrCommand::HardIron {
        axis: HmrAxis::Z,
        counts: -12,
    };
    assert_eq!(iron.to_bytes().unwrap(), b"#IC8=-12*21\r\n");
    assert_eq!(
        HmrCommand::Baud(38_400).to_bytes(),
        Err(HmrCommandError::Baud(38_400))
    );
    let bad = HmrCommand::Set {
        parameter: "DEV".into(),
        value: "1*2".into(),
    };
    assert!(matches!(bad.to_bytes(), Err(HmrCommandError::Text(_))));
}

#[test]
fn wrapped_in_sendhex() {
    // attitude.md §1.6: S91<CR> → OEM7 `SENDHEX COM2 4 5339310D`, MiLLennium `SENDHEX COM2 5339310D`.
    let oem7 = CompassPortAddress::Oem4Plus(CommPort::COM2);
    let command = send::send_dmc(oem7, DmcCommand::ContinuousOutput).unwrap();
    assert_eq!(
        command,
        Command::SendHex {
            port: CommPort::COM2,
            bytes: b"S91\r".to_vec()
        }
    );
    let text = command.to_abbreviated_ascii().unwrap();
    assert!(
        text.eq_ignore_ascii_case("SENDHEX COM2 4 5339310D\r\n"),
        "{text:?}"
    );
    let oem3 = CompassPortAddress::Oem3(Oem3Port::Com2);
    let text = send::send_dmc(oem3, DmcCommand::ContinuousOutput)
        .unwrap()
        .to_abbreviated_ascii()
        .unwrap();
    assert!(
        text.eq_ignore_ascii_case("SENDHEX COM2 5339310D\r\n"),
        "{text:?}"
    );
    // A command without terminator stays without one.
    let m = send::send_dmc(oem7, DmcCommand::Measure)
        .unwrap()
        .to_abbreviated_ascii()
        .unwrap();
    assert!(m.eq_ignore_ascii_case("SENDHEX COM2 1 4D\r\n"), "{m:?}");
    // HMR3000 commands carry their own CR LF.
    let hmr = send::send_hmr(oem7, &HmrCommand::Baud(9600)).unwrap();
    assert_eq!(
        hmr,
        Command::SendHex {
            port: CommPort::COM2,
            bytes: b"#BA4H=16T*11\r\n".to_vec()
        }
    );
    assert_eq!(
        send::send_dmc(oem7, DmcCommand::Range(0)),
        Err(SendError::Dmc(DmcCommandError::Range(0)))
    );
}
