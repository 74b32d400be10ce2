//! The read-back of the SPAN offsets (novatel.md §4.6): the receiver's INSCONFIG against what the set-up
//! sent (`[ins]`). A difference means a `SETINSTRANSLATION` / `SETINSROTATION` did not take (or another
//! tool changed it since), so the INS solution is of another point or frame than post-processing assumes:
//! each is a WARN on `/packmap/log` in the session itself.

use packmap_drivers::novatel::enums::{InsFrame, InsOffsetType};
use packmap_drivers::novatel::logs::insconfig::{InsConfig, InsOffset};

/// What the set-up sent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct InsExpected {
    pub(crate) antenna_lever_arm_m: [f64; 3],
    pub(crate) vehicle_rotation_deg: [f64; 3],
}

/// INSCONFIG holds f32 and the commands were sent with full precision: agreement is to 0.1 mm / 0.0001°,
/// far below any σ a survey uses and far above f32 rounding at 10 m.
const TOLERANCE: f64 = 1e-4;

fn differs(got: &InsOffset, want: [f64; 3]) -> bool {
    got.values
        .iter()
        .zip(want)
        .any(|(g, w)| (f64::from(*g) - w).abs() > TOLERANCE)
}

fn show(v: impl IntoIterator<Item = f64>) -> String {
    v.into_iter()
        .map(|x| format!("{x:.4}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Every way the receiver's offsets differ from the set-up's, as messages naming the key.
pub(crate) fn mismatches(c: &InsConfig, want: &InsExpected) -> Vec<String> {
    let mut out = Vec::new();
    let checks = [
        (
            "SETINSTRANSLATION ANT1",
            "ins.antenna_lever_arm_m",
            c.translation(InsOffsetType::ANT1),
            want.antenna_lever_arm_m,
        ),
        (
            "SETINSROTATION RBV",
            "ins.vehicle_rotation_deg",
            c.rotation(InsOffsetType::RBV),
            want.vehicle_rotation_deg,
        ),
    ];
    for (command, key, got, want) in checks {
        match got {
            None => out.push(format!(
                "INSCONFIG read-back: the receiver reports no {command} offset; {key} = [{}] was not applied",
                show(want)
            )),
            Some(got) if got.frame != InsFrame::IMUBODY => out.push(format!(
                "INSCONFIG read-back: {command} is in frame {}, the set-up sends IMUBODY",
                got.frame
            )),
            Some(got) if differs(got, want) => out.push(format!(
                "INSCONFIG read-back: the receiver's {command} is [{}], {key} = [{}] was not applied",
                show(got.values.map(f64::from)),
                show(want)
            )),
            Some(_) => {}
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn offset(kind: InsOffsetType, values: [f32; 3]) -> InsOffset {
        InsOffset {
            offset_type: kind,
            frame: InsFrame::IMUBODY,
            values,
            sigma: [0.01; 3],
            source: 4,
        }
    }

    fn config(translations: Vec<InsOffset>, rotations: Vec<InsOffset>) -> InsConfig {
        InsConfig {
            imu_type: 41,
            fixed: [0; 56],
            translations,
            rotations,
            trailing: Vec::new(),
        }
    }

    #[test]
    fn applied_offsets_pass_and_missing_or_different_ones_are_named() {
        let want = InsExpected {
            antenna_lever_arm_m: [0.1, -0.25, 0.9],
            vehicle_rotation_deg: [0.0, 0.0, 90.0],
        };
        let good = config(
            vec![offset(InsOffsetType::ANT1, [0.1, -0.25, 0.9])],
            vec![offset(InsOffsetType::RBV, [0.0, 0.0, 90.0])],
        );
        assert!(mismatches(&good, &want).is_empty());
        // The INSCONFIG of oem7_ins1.gps: no translation, RBV 0 0 0.
        let factory = config(Vec::new(), vec![offset(InsOffsetType::RBV, [0.0; 3])]);
        let found = mismatches(&factory, &want);
        assert_eq!(found.len(), 2, "{found:?}");
        assert!(
            found[0].contains("no SETINSTRANSLATION ANT1")
                && found[0].contains("0.1000 -0.2500 0.9000")
        );
        assert!(
            found[1].contains("[0.0000 0.0000 0.0000]")
                && found[1].contains("ins.vehicle_rotation_deg")
        );
        // 0.2 mm off is a difference; f32 rounding is not.
        let off = config(
            vec![offset(InsOffsetType::ANT1, [0.1002, -0.25, 0.9])],
            vec![offset(InsOffsetType::RBV, [0.0, 0.0, 90.0])],
        );
        assert_eq!(mismatches(&off, &want).len(), 1);
    }
}
