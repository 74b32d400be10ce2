//! `packmap calibrate camera --convert` (issue 16, item 4): the DC260 camera file to the PhotoModeler
//! convention and back through the command, both ways exact to a micro-pixel for square pixels; a
//! file without the pixel size is refused naming the key, and the input is never overwritten.

use crate::support;

const DC260: &str = "[camera]\nid = \"dc260\"\nwidth_px = 1536\nheight_px = 1024\npixel_size_um = 4.85\n\n[interior]\nc = 1702.4\nxo = 765.2\nyo = 509.8\nk1 = 3.74e-8\nk2 = -2.53e-14\np1 = 2.0e-7\np2 = -1.5e-7\n";

fn convert(input: &std::path::Path, output: &std::path::Path) -> std::process::Output {
    support::cli::command()
        .args(["calibrate", "camera", "--convert"])
        .arg(input)
        .arg("-o")
        .arg(output)
        .output()
        .expect("run packmap calibrate camera --convert")
}

/// The worst residual [px] the command printed.
fn worst_px(out: &std::process::Output) -> f64 {
    let text = String::from_utf8_lossy(&out.stdout);
    let at = text.find("worst residual ").expect("a worst residual") + "worst residual ".len();
    text[at..].split(' ').next().unwrap().parse().unwrap()
}

#[test]
fn a_camera_file_goes_to_photomodeler_and_back() {
    let dir = tempfile::tempdir().unwrap();
    let cam = dir.path().join("dc260.toml");
    std::fs::write(&cam, DC260).unwrap();
    let pm = dir.path().join("dc260-pm.toml");
    let run = convert(&cam, &pm);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(
        worst_px(&run) < 1e-5,
        "{}",
        String::from_utf8_lossy(&run.stdout)
    );
    let doc: toml::Table = toml::from_str(&std::fs::read_to_string(&pm).unwrap()).unwrap();
    let t = doc["photomodeler"].as_table().expect("[photomodeler]");
    let s = 0.00485;
    let f = |k: &str| t[k].as_float().unwrap();
    assert!((f("focal_mm") - 1702.4 * s).abs() < 1e-9);
    assert!((f("xp_mm") - 765.2 * s).abs() < 1e-9);
    assert!((f("k1") - 3.74e-8 / (s * s)).abs() < 1e-9 * f("k1"));
    // y flips: P2 = −p2/s.
    assert!((f("p2") - 1.5e-7 / s).abs() < 1e-9 * f("p2"));

    let back = dir.path().join("back.toml");
    let run = convert(&pm, &back);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(worst_px(&run) < 1e-5);
    let doc: toml::Table = toml::from_str(&std::fs::read_to_string(&back).unwrap()).unwrap();
    let io = doc["interior"].as_table().unwrap();
    for (k, v, tol) in [
        ("c", 1702.4, 1e-6),
        ("xo", 765.2, 1e-6),
        ("yo", 509.8, 1e-6),
        ("k1", 3.74e-8, 1e-15),
        ("k2", -2.53e-14, 1e-20),
    ] {
        let got = io[k].as_float().unwrap();
        assert!((got - v).abs() < tol, "{k}: {got} vs {v}");
    }
    assert_eq!(
        std::fs::read_to_string(&cam).unwrap(),
        DC260,
        "input untouched"
    );

    // Refusals: no pixel size; the output over the input.
    let nopx = dir.path().join("nopx.toml");
    std::fs::write(&nopx, DC260.replace("pixel_size_um = 4.85\n", "")).unwrap();
    let run = convert(&nopx, &dir.path().join("x.toml"));
    assert!(!run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("pixel_size_um: missing"));
    let run = convert(&cam, &cam);
    assert!(!run.status.success());
    assert_eq!(std::fs::read_to_string(&cam).unwrap(), DC260);
}
