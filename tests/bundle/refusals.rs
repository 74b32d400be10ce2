//! Refusals of the engine at the structure of the network (issue 14, item 4): a network without a
//! datum, or with a part that has none, is refused naming a photo or point of that part, never
//! solved into NaN.

use crate::support::bundle_sim::{Config, observe, truth};
use packmap::bundle::adjust::{self, AdjustError, Options};
use packmap::bundle::problem::Network;

/// The datum part of the message (§5.3).
const NO_DATUM: &str =
    ": the datum is probably not defined (add control, GPS or use datum.kind = \"inner\")";

/// The item a singular-normals refusal names, after checking the rest of its text.
fn named(e: &AdjustError) -> String {
    let text = e.to_string();
    assert!(matches!(e, AdjustError::Singular(_)), "{text}");
    let item = text
        .strip_prefix("singular normal equations at ")
        .and_then(|t| t.strip_suffix(NO_DATUM))
        .unwrap_or_else(|| panic!("{text}"));
    eprintln!("refused: {text}");
    item.to_string()
}

#[test]
fn a_free_network_is_refused_naming_a_photo_parameter() {
    let cfg = Config::free_network();
    let mut t = truth(3, &cfg);
    let mut net = observe(&mut t, 17, &cfg);
    let e = adjust::adjust(&mut net, &Options::default()).expect_err("no datum");
    let item = named(&e);
    let photo = net
        .photos
        .iter()
        .find(|p| item.starts_with(&format!("photo {} ", p.id)));
    assert!(photo.is_some(), "names a photo of the network: {item}");
}

/// Group A has GPS and attitude on every photo; group B (its own photos, points and camera entry) has
/// neither and shares no point with A, so only B lacks a datum.
fn two_groups() -> Network {
    let cfg = Config::default();
    let mut ta = truth(3, &cfg);
    let mut net = observe(&mut ta, 17, &cfg);
    let free = Config::free_network();
    let mut tb = truth(5, &free);
    let b = observe(&mut tb, 19, &free);
    let (nc, nph, npt) = (net.cameras.len(), net.photos.len(), net.points.len());
    net.cameras.extend(b.cameras);
    net.photos.extend(b.photos.into_iter().map(|mut p| {
        p.id = format!("B{}", p.id);
        p.camera += nc;
        p
    }));
    net.points.extend(b.points.into_iter().map(|mut p| {
        p.id = format!("B{}", p.id);
        p
    }));
    net.image.extend(b.image.into_iter().map(|mut o| {
        o.photo += nph;
        o.point += npt;
        o
    }));
    net
}

#[test]
fn a_group_without_datum_is_refused_naming_one_of_its_photos_or_points() {
    let mut net = two_groups();
    let e = adjust::adjust(&mut net, &Options::default()).expect_err("group B has no datum");
    let item = named(&e);
    assert!(
        item.starts_with("photo B") || item.starts_with("point B"),
        "names an item of group B: {item}"
    );
}
