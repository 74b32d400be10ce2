//! `packmap calibrate camera --convert FILE -o OUT` (cli.md): a camera file in packmap's model
//! becomes a `[photomodeler]` file in the PhotoModeler / DBAT convention and back, by refitting one
//! model to the other on a 16 px grid (calibrate::photomodeler); the worst residual is printed.

use std::path::Path;

use anyhow::{Context, bail};

use crate::bundle::camera::Interior;
use crate::calibrate::photomodeler::{self, Converted, PhotoModeler};
use crate::project::camera_file::{CameraFile, CameraSection, InteriorSection};

#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct PhotoModelerFile {
    photomodeler: PhotoModeler,
}

fn report<T>(from: &Path, to: &Path, what: &str, c: &Converted<T>) {
    println!(
        "converted {} → {} ({what}): worst residual {:.6} px, rms {:.6} px over {} grid nodes",
        from.display(),
        to.display(),
        c.worst_px,
        c.rms_px,
        c.nodes
    );
}

pub(crate) fn run(input: &Path, output: &Path) -> anyhow::Result<()> {
    let text = crate::input::read_to_string(input)
        .with_context(|| format!("reading {}", input.display()))?;
    let doc: toml::Table =
        toml::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {e}", input.display()))?;
    let out = if doc.contains_key("photomodeler") {
        let f: PhotoModelerFile =
            toml::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {e}", input.display()))?;
        let c = photomodeler::to_packmap(&f.photomodeler)
            .map_err(|e| anyhow::anyhow!("{}: [photomodeler] {e}", input.display()))?;
        report(input, output, "to packmap's model", &c);
        packmap_file(input, &f.photomodeler, &c.result)
    } else {
        let f = CameraFile::read(input)?;
        let size = f.image_size(input)?;
        let Some(um) = f.camera.pixel_size_um else {
            bail!(
                "{}: [camera] pixel_size_um: missing; the PhotoModeler convention is in mm, so the conversion needs the pixel size",
                input.display()
            );
        };
        let io = Interior {
            values: f.interior.values(),
        };
        let c = photomodeler::from_packmap(&io, size, um * 1e-3)
            .map_err(|e| anyhow::anyhow!("{}: {e}", input.display()))?;
        report(input, output, "to the PhotoModeler convention", &c);
        format!(
            "# PhotoModeler / DBAT convention (mm, aspect before the distortion), converted by packmap from {}\n{}",
            input.display(),
            toml::to_string(&PhotoModelerFile {
                photomodeler: c.result,
            })?
        )
    };
    std::fs::write(output, out).with_context(|| format!("writing {}", output.display()))?;
    Ok(())
}

/// A packmap camera file for the converted interior orientation, named after the input file.
fn packmap_file(input: &Path, pm: &PhotoModeler, io: &Interior) -> String {
    let id = input
        .file_stem()
        .map_or_else(|| "camera".into(), |s| s.to_string_lossy().into_owned());
    let file = CameraFile {
        camera: CameraSection {
            id,
            model: None,
            width_px: Some(pm.width_px),
            height_px: Some(pm.height_px),
            pixel_size_um: Some(pm.fw_mm / f64::from(pm.width_px) * 1e3),
        },
        interior: InteriorSection::from_values(io.values, [None; 10]),
        estimate: Default::default(),
        lever_arm: None,
        boresight: None,
    };
    format!(
        "# packmap camera file, converted from the PhotoModeler convention of {}\n{}",
        input.display(),
        file.to_toml()
    )
}
