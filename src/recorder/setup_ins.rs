//! The SPAN part of the OEM7 set-up (novatel.md §4.6): the INS's antenna lever arm and vehicle rotation,
//! then the INS logs. Each command is sent and its `<OK` / `<ERROR` checked like every set-up command
//! (`setup_plan`); the receiver's own record of the offsets (INSCONFIG) is then compared with the
//! configuration as it arrives (`records_from_logs::ins_readback`).

use std::time::Duration;

use packmap_drivers::novatel::enums::PortAddress;

use super::setup_step::{OnError, PlanError, Step, log_line};
use crate::config::{Config, Ins, Trigger};

fn values(v: [f64; 3]) -> String {
    v.map(|x| x.to_string()).join(" ")
}

/// `SETINSTRANSLATION ANT1 x y z σx σy σz IMUBODY` and `SETINSROTATION RBV x y z σx σy σz` (OEM7 manual,
/// SPAN commands): without them the INS has no lever arm and its solution is of the wrong point and
/// frame, so an `<ERROR` stops start-up.
pub(crate) fn offset_steps(ins: &Ins, timeout: Duration) -> [Step; 2] {
    [
        Step {
            command: format!(
                "SETINSTRANSLATION ANT1 {} {} IMUBODY",
                values(ins.antenna_lever_arm_m),
                values(ins.antenna_lever_arm_sigma_m)
            ),
            on_error: OnError::Fail,
            timeout,
        },
        Step {
            command: format!(
                "SETINSROTATION RBV {} {}",
                values(ins.vehicle_rotation_deg),
                values(ins.vehicle_rotation_sigma_deg)
            ),
            on_error: OnError::Fail,
            timeout,
        },
    ]
}

/// The INS logs at survey rates: INSPVASB (the trajectory, 20 Hz by default), INSPVAXB and INSSTDEVB (σ,
/// 1 Hz), INSCONFIGB on change (the read-back), and with `[mark]` the mark's MARKxPVAB ONNEW (DOC7: "should
/// only be requested with the ONCHANGED or ONNEW trigger"; ONMARK triggers synchronous logs on MK1I only).
pub(crate) fn ins_logs(
    p: PortAddress,
    config: &Config,
) -> Result<Vec<(String, OnError)>, PlanError> {
    let ins = &config.ins;
    let mut logs = vec![
        (
            log_line(p, "INSPVASB", Trigger::Ontime, Some(ins.pva_period_s), None)?,
            OnError::Fail,
        ),
        (
            log_line(
                p,
                "INSPVAXB",
                Trigger::Ontime,
                Some(ins.pvax_period_s),
                None,
            )?,
            OnError::Fail,
        ),
        (
            log_line(
                p,
                "INSSTDEVB",
                Trigger::Ontime,
                Some(ins.stdev_period_s),
                None,
            )?,
            OnError::Fail,
        ),
        (
            log_line(p, "INSCONFIGB", Trigger::Onchanged, None, None)?,
            OnError::Warn,
        ),
    ];
    if config.mark.enabled {
        let n = config.mark.input.to_ascii_uppercase();
        let n = n.trim_start_matches("MARK");
        // MARK1PVA and MARK2PVA only: MARK3PVA/MARK4PVA are not in this receiver table.
        logs.push((
            log_line(p, &format!("MARK{n}PVAB"), Trigger::Onnew, None, None)?,
            OnError::Fail,
        ));
    }
    Ok(logs)
}
