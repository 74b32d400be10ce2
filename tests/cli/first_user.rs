//! What a first user trips over, one case each: a folder of PNG photos, a state folder named in
//! place of a session, paths that move with the project, a failed `project new` that leaves folders
//! behind, `simulate -o` over an earlier simulation, a bare project path, and the summary line's
//! grammar. The tutorial's two processes that stop by themselves are in
//! tests/postprocess/field_day.rs.

use crate::support;
use crate::support::cli::{parts, run_in};
use std::path::Path;

fn simulate(dir: &Path) {
    let scenario =
        packmap::sim::scenario::Scenario::parse(packmap::sim::scenario::DEMO_TOML, "demo.toml")
            .expect("demo scenario");
    packmap::sim::output::simulate_to_dir(&scenario, &dir.join("sim")).expect("simulate");
}

/// The photos of the simulated survey as small PNGs without EXIF, as `simulate --images` writes
/// them (rendered at full size they take a minute in a debug build).
fn png_photos(dir: &Path, folder: &str) -> Vec<String> {
    let list = std::fs::read_to_string(dir.join("sim/images.txt")).expect("images.txt");
    let names: Vec<String> = list
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| l.trim().to_string())
        .collect();
    std::fs::create_dir_all(dir.join(folder)).expect("folder");
    for name in &names {
        image::GrayImage::from_pixel(8, 6, image::Luma([128]))
            .save(dir.join(folder).join(format!("{name}.png")))
            .expect("png");
    }
    names
}

fn project_new(dir: &Path, session: &str, images: &str, output: &str) -> (bool, String, String) {
    parts(&run_in(
        [
            "project",
            "new",
            session,
            "--images",
            images,
            "--trajectory",
            "sim/trajectory.pos",
            "-o",
            output,
        ],
        dir,
    ))
}

#[test]
fn project_new_takes_a_folder_of_pngs_and_writes_paths_relative_to_the_project() {
    let tmp = support::external::temp_dir("first_user_png");
    let dir = tmp.path();
    simulate(dir);
    let names = png_photos(dir, "photos");
    assert_eq!(names.len(), 12);
    let (ok, out, err) = project_new(dir, "sim/session.mcap", "photos", "survey/project.toml");
    assert!(ok, "{out}\n{err}");
    assert!(
        out.contains("12 marks on MARK1, 12 images, 12 paired"),
        "{out}"
    );
    // PNGs carry no EXIF: the exposure offset is the recorder's, and the user is told why.
    assert!(err.contains("carry no EXIF exposure time"), "{err}");
    let project = std::fs::read_to_string(dir.join("survey/project.toml")).expect("project");
    assert!(
        project.contains("# Paths are relative to this file."),
        "{project}"
    );
    assert!(project.contains("images = \"../photos\""), "{project}");
    assert!(
        project.contains("sessions = [\"../sim/session.mcap\"]"),
        "{project}"
    );
    assert!(
        project.contains("file = \"../sim/trajectory.pos\""),
        "{project}"
    );
    let root = dir.canonicalize().expect("canonical");
    assert!(
        !project.contains(&root.display().to_string()),
        "an absolute path in the project:\n{project}"
    );
    // And it post-processes where it lies.
    let (ok, out, err) = parts(&run_in(
        [
            "postprocess",
            "--project",
            "survey/project.toml",
            "-o",
            "survey/out",
            "--no-adjust",
        ],
        dir,
    ));
    assert!(ok, "{out}\n{err}");
}

#[test]
fn an_image_folder_that_is_empty_or_has_one_photo_twice_is_refused() {
    let tmp = support::external::temp_dir("first_user_folders");
    let dir = tmp.path();
    simulate(dir);
    std::fs::create_dir(dir.join("empty")).expect("empty");
    std::fs::write(dir.join("empty/notes.txt"), "no photo").expect("notes");
    let (ok, _, err) = project_new(dir, "sim/session.mcap", "empty", "a/project.toml");
    assert!(!ok);
    assert!(
        err.contains(
            "empty: no image files in this folder (looked for .jpg, .jpeg, .png, .tif, .tiff)"
        ),
        "{err}"
    );
    let names = png_photos(dir, "twice");
    std::fs::copy(
        dir.join(format!("twice/{}.png", names[3])),
        dir.join(format!("twice/{}.jpg", names[3])),
    )
    .expect("copy");
    let (ok, _, err) = project_new(dir, "sim/session.mcap", "twice", "b/project.toml");
    assert!(!ok);
    assert!(
        err.contains(&format!(
            "photo \"{0}\" has two files, twice/{0}.jpg and twice/{0}.png",
            names[3]
        )),
        "{err}"
    );
}

#[test]
fn a_state_folder_in_place_of_a_session_names_its_sessions() {
    let tmp = support::external::temp_dir("first_user_state");
    let dir = tmp.path();
    simulate(dir);
    let session = dir.join("state/sessions/20261225T081500Z");
    std::fs::create_dir_all(&session).expect("session");
    std::fs::copy(dir.join("sim/session.mcap"), session.join("0001.mcap")).expect("segment");
    let (ok, _, err) = project_new(dir, "state", "sim/images.txt", "survey/project.toml");
    assert!(!ok);
    assert!(
        err.contains("state: no segments")
            && err.contains("name a session in it, state/sessions/<ID>")
            && err.contains("state/sessions/20261225T081500Z"),
        "{err}"
    );
}

#[test]
fn a_project_new_that_fails_leaves_no_folder_behind() {
    let tmp = support::external::temp_dir("first_user_cleanup");
    let dir = tmp.path();
    simulate(dir);
    let list = std::fs::read_to_string(dir.join("sim/images.txt")).expect("list");
    let eleven: Vec<&str> = list.lines().filter(|l| !l.is_empty()).skip(1).collect();
    std::fs::write(dir.join("sim/eleven.txt"), eleven.join("\n")).expect("eleven");
    let (ok, _, err) = project_new(
        dir,
        "sim/session.mcap",
        "sim/eleven.txt",
        "deep/a/b/project.toml",
    );
    assert!(!ok);
    assert!(err.contains("11 images but 12 marks"), "{err}");
    // The images list names photos without EXIF: the advice does not send the user to EXIF.
    assert!(err.contains("cannot pair them"), "{err}");
    assert!(!dir.join("deep").exists(), "deep/ was left behind");
}

#[test]
fn simulate_does_not_write_over_an_earlier_simulation_without_force() {
    let tmp = support::external::temp_dir("first_user_simulate");
    let dir = tmp.path();
    simulate(dir);
    let before = std::fs::read(dir.join("sim/trajectory.pos")).expect("pos");
    std::fs::write(dir.join("sim/trajectory.pos"), b"edited").expect("edit");
    let (ok, _, err) = parts(&run_in(["simulate", "-o", "sim"], dir));
    assert!(!ok);
    assert!(
        err.contains("-o sim: not empty") && err.contains("--force"),
        "{err}"
    );
    assert_eq!(
        std::fs::read(dir.join("sim/trajectory.pos")).expect("pos"),
        b"edited"
    );
    let (ok, out, err) = parts(&run_in(["simulate", "-o", "sim", "--force"], dir));
    assert!(ok, "{out}\n{err}");
    assert_eq!(
        std::fs::read(dir.join("sim/trajectory.pos")).expect("pos"),
        before
    );
}

#[test]
fn a_bare_project_path_is_answered_with_the_flag_and_the_summary_reads_as_english() {
    let tmp = support::external::temp_dir("first_user_words");
    let dir = tmp.path();
    simulate(dir);
    let (ok, _, err) = parts(&run_in(["postprocess", "sim/project.toml"], dir));
    assert!(!ok);
    assert!(
        err.contains(
            "Did you mean `--project`? The project file is named with it: packmap postprocess --project sim/project.toml"
        ),
        "{err}"
    );
    let (ok, out, err) = parts(&run_in(
        [
            "postprocess",
            "--project",
            "sim/project.toml",
            "-o",
            "out",
            "--no-adjust",
        ],
        dir,
    ));
    assert!(ok, "{out}\n{err}");
    let (ok, out, err) = parts(&run_in(
        [
            "adjust",
            "--project",
            "sim/project.toml",
            "--from",
            "out",
            "-o",
            "adjusted",
        ],
        dir,
    ));
    assert!(ok, "{out}\n{err}");
    assert!(out.contains("project \"demo\": σ0 = "), "{out}");
    assert!(out.contains(", 12 photos, 13 points, "), "{out}");
    assert!(
        !out.contains(" 1 iterations") && !out.contains(" 1 rejections"),
        "{out}"
    );
    assert!(!err.contains("1 observations"), "{err}");
}

#[test]
fn project_new_names_a_segment_cut_short() {
    let tmp = support::external::temp_dir("first_user_cut");
    let dir = tmp.path();
    simulate(dir);
    // A card pulled after the last mark: the summary and the footer are missing.
    let b = std::fs::read(dir.join("sim/session.mcap")).expect("session");
    std::fs::write(dir.join("cut.mcap"), &b[..b.len() - 3000]).expect("cut");
    let (ok, out, err) = project_new(dir, "cut.mcap", "sim/images.txt", "survey/project.toml");
    assert!(ok, "{out}\n{err}");
    assert!(
        err.contains("cut.mcap: read up to a cut after ")
            && err.contains("what followed it is not in the project"),
        "{err}"
    );
}
