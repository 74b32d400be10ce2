//! Bringing the link up (recording.md §3.2 steps 2, 4, 5; §3.3 disconnect): open the port, find the
//! receiver's baud rate, switch it to `serial.baud` when it is elsewhere, then run the set-up
//! sequence. Used at start (`phase:"setup"`) and after every disconnect (`phase:"reconnect"`).

use std::cell::Cell;
use std::rc::Rc;
use std::time::Duration;

use tokio_serial::SerialStream;

use crate::config::{Config, Family};

use super::handshake::{Context, Handshake, SetupError, Warning};
use super::pipeline::Pipeline;
use super::serial::{self, OpenError};
use super::setup_plan::Step;
use crate::record::clock::now_unix_ns;

/// How long the probe listens before asking (§3.2 step 4).
const PROBE_LISTEN: Duration = Duration::from_millis(1200);

#[derive(Debug, thiserror::Error)]
pub(crate) enum ConnectError {
    #[error(transparent)]
    Open(#[from] OpenError),
    #[error(transparent)]
    Setup(#[from] SetupError),
    #[error(
        "no NovAtel receiver answered on {path} at {rates}; check cabling, receiver.port, and that \
         no other program holds the port"
    )]
    NotFound { path: String, rates: String },
    #[error(
        "the receiver answered on {path} at {found} baud but not at {wanted} baud after \
         \"{command}\"; it was left at {found} baud"
    )]
    SwitchFailed {
        path: String,
        found: u32,
        wanted: u32,
        command: String,
    },
}

pub(crate) struct Connected {
    pub(crate) port: SerialStream,
    pub(crate) baud: u32,
    pub(crate) warnings: Vec<Warning>,
}

/// The rate change command at the found rate (§3.2 step 4).
pub(crate) fn switch_command(family: Family, port: &str, baud: u32) -> String {
    match family {
        Family::Oem7 | Family::Oem6 => format!("SERIALCONFIG {port} {baud} N 8 1 N OFF"),
        Family::Oem4 => format!("COM {port} {baud} N 8 1 N OFF ON"),
        Family::Oem3 => format!("{port} {baud},N,8,1,N,OFF,ON"),
    }
}

fn context(config: &Config, phase: &'static str, baud: u32) -> Context {
    Context {
        phase,
        family: config.receiver.family,
        baud,
        path: config.serial.path.clone(),
        retries: config.receiver.command_retries,
    }
}

async fn probe(
    config: &Config,
    port: &mut SerialStream,
    pipeline: &mut Pipeline,
    baud: u32,
    progress: &Rc<Cell<u64>>,
) -> Result<bool, SetupError> {
    let mut hs = Handshake::new(
        port,
        pipeline,
        context(config, "baud_discovery", baud),
        config.serial.read_buffer_bytes,
    );
    let p = progress.clone();
    hs.progress = Some(Box::new(move || p.set(now_unix_ns() / 1_000_000)));
    hs.probe(PROBE_LISTEN, &config.receiver.port.to_ascii_uppercase())
        .await
}

/// Find the rate, switching the receiver to `serial.baud` if needed. Returns the open port at
/// `serial.baud`.
async fn discover(
    config: &Config,
    pipeline: &mut Pipeline,
    progress: &Rc<Cell<u64>>,
) -> Result<SerialStream, ConnectError> {
    let path = &config.serial.path;
    let wanted = config.serial.baud;
    let mut rates = vec![wanted];
    for &r in &config.serial.discover_bauds {
        if !rates.contains(&r) {
            rates.push(r);
        }
    }
    for (i, &rate) in rates.iter().enumerate() {
        if i > 0 {
            // A baud change: the framer must not join bytes across it (§1.2).
            pipeline.link_lost(now_unix_ns());
        }
        let mut port = serial::open(path, rate)?;
        progress.set(now_unix_ns() / 1_000_000);
        if !probe(config, &mut port, pipeline, rate, progress).await? {
            continue;
        }
        if rate == wanted {
            return Ok(port);
        }
        let command = switch_command(
            config.receiver.family,
            &config.receiver.port.to_ascii_uppercase(),
            wanted,
        );
        tracing::info!("receiver found at {rate} baud on {path}; switching it to {wanted}");
        {
            let mut hs = Handshake::new(
                &mut port,
                pipeline,
                context(config, "baud_discovery", rate),
                config.serial.read_buffer_bytes,
            );
            hs.send_unanswered(&command).await?;
        }
        // Let the receiver finish the answer at the old rate before the port changes under it.
        tokio::time::sleep(Duration::from_millis(300)).await;
        drop(port);
        pipeline.link_lost(now_unix_ns());
        let mut port = serial::open(path, wanted)?;
        if probe(config, &mut port, pipeline, wanted, progress).await? {
            return Ok(port);
        }
        drop(port);
        pipeline.link_lost(now_unix_ns());
        return Err(ConnectError::SwitchFailed {
            path: path.clone(),
            found: rate,
            wanted,
            command,
        });
    }
    Err(ConnectError::NotFound {
        path: path.clone(),
        rates: rates
            .iter()
            .map(u32::to_string)
            .collect::<Vec<_>>()
            .join(", "),
    })
}

/// Open, discover (when configured) and set up. `progress` is stamped (Unix ms) at every step, for
/// the watchdog.
pub(crate) async fn connect(
    config: &Config,
    steps: &[Step],
    pipeline: &mut Pipeline,
    phase: &'static str,
    progress: &Rc<Cell<u64>>,
) -> Result<Connected, ConnectError> {
    let baud = config.serial.baud;
    let mut port = if config.serial.discover_baud {
        discover(config, pipeline, progress).await?
    } else {
        serial::open(&config.serial.path, baud)?
    };
    let warnings = {
        let mut hs = Handshake::new(
            &mut port,
            pipeline,
            context(config, phase, baud),
            config.serial.read_buffer_bytes,
        );
        let p = progress.clone();
        hs.progress = Some(Box::new(move || p.set(now_unix_ns() / 1_000_000)));
        hs.run(steps).await?
    };
    Ok(Connected {
        port,
        baud,
        warnings,
    })
}
