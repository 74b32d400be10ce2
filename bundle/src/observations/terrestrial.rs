//! Terrestrial observations (bundle.md §3.6; thesis 5.3.1, Table 6.9): distances, height differences,
//! azimuths, horizontal and vertical angles, coordinate differences and heights between points and
//! perspective centres, computed in the station's local level
//! `Δ = (R_ll^M)ᵀ(X_to − X_from) + (ht − hi)·up`. Refraction and deflection of the vertical are ignored
//! (< 100 m, §3.6).

use nalgebra::{Matrix3, RowVector3, Vector3};

use super::{Kind, Row};
use crate::frames::MappingFrame;
use crate::geodesy::{ecef_to_enu_rad, ecef_to_geodetic_rad};
use crate::params::Layout;
use crate::problem::{Network, Station, TerrestrialKind, TerrestrialObservation};
use crate::rotation::{skew, wrap};

/// Position of a station and its Jacobians: (reduced first column, 3×3 block) pairs and, for an
/// eliminated point, its index.
struct Located {
    x: Vector3<f64>,
    eliminated: Option<usize>,
    blocks: Vec<(usize, Matrix3<f64>)>,
}

/// A station's position in the mapping frame: the point, or the photo's perspective centre.
pub fn station_position(net: &Network, s: Station) -> Vector3<f64> {
    match s {
        Station::Point(j) => net.points[j].position,
        Station::Photo(i) => {
            let ph = &net.photos[i];
            ph.perspective_centre(&net.cameras[ph.camera].lever_arm)
        }
    }
}

fn locate(net: &Network, layout: &Layout, s: Station) -> Located {
    match s {
        Station::Point(j) => {
            let mut blocks = Vec::new();
            if let Some(c) = layout.reduced_point[j] {
                blocks.push((c, Matrix3::identity()));
            }
            Located {
                x: station_position(net, s),
                eliminated: layout.point[j],
                blocks,
            }
        }
        Station::Photo(i) => {
            let ph = &net.photos[i];
            let cam = &net.cameras[ph.camera];
            let r_cm = ph.rotation.transpose();
            let mut blocks = Vec::new();
            if let Some(c) = layout.photo_position[i] {
                blocks.push((c, Matrix3::identity()));
            }
            // r_c = p − R_c^M a with R ← R exp([δ]×): ∂r_c/∂δ = −[R_c^M a]×, ∂r_c/∂a = −R_c^M (§3.6).
            if let Some(c) = layout.photo_rotation[i] {
                blocks.push((c, -skew(&(r_cm * cam.lever_arm))));
            }
            if let Some(c) = layout.lever_arm[ph.camera] {
                blocks.push((c, -r_cm));
            }
            Located {
                x: station_position(net, s),
                eliminated: None,
                blocks,
            }
        }
    }
}

/// The quantity of `kind` at Δ and its gradient with respect to Δ (one line of Δ's components).
fn quantity(kind: TerrestrialKind, d: &Vector3<f64>) -> (f64, RowVector3<f64>) {
    let (e, n, u) = (d.x, d.y, d.z);
    let h2 = e * e + n * n;
    let h = h2.sqrt();
    match kind {
        TerrestrialKind::SlopeDistance => {
            let s = d.norm();
            (s, (d / s).transpose())
        }
        TerrestrialKind::HzDistance => (h, RowVector3::new(e / h, n / h, 0.0)),
        TerrestrialKind::HeightDiff => (u, RowVector3::new(0.0, 0.0, 1.0)),
        TerrestrialKind::Azimuth | TerrestrialKind::HzAngle => {
            (e.atan2(n), RowVector3::new(n / h2, -e / h2, 0.0))
        }
        TerrestrialKind::VerticalAngle | TerrestrialKind::ZenithAngle => {
            let s2 = h2 + u * u;
            let g = RowVector3::new(-u * e / (h * s2), -u * n / (h * s2), h / s2);
            let v = u.atan2(h);
            if kind == TerrestrialKind::ZenithAngle {
                (std::f64::consts::FRAC_PI_2 - v, -g)
            } else {
                (v, g)
            }
        }
        TerrestrialKind::CoordDiff(k) => {
            let mut g = RowVector3::zeros();
            g[k] = 1.0;
            (d[k], g)
        }
        // Height is not a function of Δ; see `height`.
        TerrestrialKind::Height => (0.0, RowVector3::zeros()),
    }
}

/// The height of a mapping-frame position and its gradient: ellipsoidal h in ECEF (the gradient is the
/// ellipsoid normal), U in a local-level mapping frame (§3.6).
fn height(frame: &MappingFrame, x: &Vector3<f64>) -> (f64, RowVector3<f64>) {
    match frame {
        MappingFrame::Ecef => {
            let (lat, lon, h) = ecef_to_geodetic_rad(x);
            (h, ecef_to_enu_rad(lat, lon).row(2).into_owned())
        }
        MappingFrame::LocalLevel { .. } | MappingFrame::Local => {
            (x.z, RowVector3::new(0.0, 0.0, 1.0))
        }
    }
}

/// Predicted value of observation `t` at the network's current values (metres or radians).
pub fn predicted(net: &Network, t: &TerrestrialObservation) -> f64 {
    let from = station_position(net, t.station);
    let l = &t.local_level_to_mapping;
    let delta = |to: Station| {
        l.transpose() * (station_position(net, to) - from) + Vector3::z() * (t.ht - t.hi)
    };
    match (t.kind, t.target, t.backsight) {
        (TerrestrialKind::Height, _, _) => height(&net.frame, &from).0,
        (TerrestrialKind::HzAngle, Some(to), Some(back)) => {
            let fore = quantity(TerrestrialKind::Azimuth, &delta(to)).0;
            let back = quantity(TerrestrialKind::Azimuth, &delta(back)).0;
            (fore - back).rem_euclid(std::f64::consts::TAU)
        }
        (kind, Some(to), _) => quantity(kind, &delta(to)).0,
        _ => f64::NAN,
    }
}

/// Linearise terrestrial observation `k`; `None` when inactive or when a station is no longer in the
/// adjustment.
pub(crate) fn linearise(net: &Network, layout: &Layout, k: usize) -> Option<Row> {
    let t = &net.terrestrial[k];
    if !t.active {
        return None;
    }
    let alive = |s: Station| match s {
        Station::Point(j) => net.points[j].active,
        Station::Photo(i) => net.photos[i].active,
    };
    if !t.stations().all(alive) {
        return None;
    }
    let cov = Matrix3::new(t.sigma * t.sigma, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
    let mut row = Row::with_components(Kind::Terrestrial(k), &cov, [true, false, false], 1)?;
    let station = locate(net, layout, t.station);
    let lt = t.local_level_to_mapping.transpose();
    // (located station, ∂f/∂X of that station) for every station involved.
    let mut terms: Vec<(Located, RowVector3<f64>)> = Vec::new();
    let value = match (t.kind, t.target, t.backsight) {
        (TerrestrialKind::Height, _, _) => {
            let (h, g) = height(&net.frame, &station.x);
            terms.push((station, g));
            h
        }
        (TerrestrialKind::HzAngle, Some(to), Some(back)) => {
            let to = locate(net, layout, to);
            let back = locate(net, layout, back);
            let up = Vector3::z() * (t.ht - t.hi);
            let (af, gf) = quantity(TerrestrialKind::Azimuth, &(lt * (to.x - station.x) + up));
            let (ab, gb) = quantity(TerrestrialKind::Azimuth, &(lt * (back.x - station.x) + up));
            let (gf, gb) = (gf * lt, gb * lt);
            terms.push((station, gb - gf));
            terms.push((to, gf));
            terms.push((back, -gb));
            af - ab
        }
        (kind, Some(to), _) => {
            let to = locate(net, layout, to);
            let d = lt * (to.x - station.x) + Vector3::z() * (t.ht - t.hi);
            let (q, g) = quantity(kind, &d);
            let g = g * lt;
            terms.push((station, -g));
            terms.push((to, g));
            q
        }
        _ => return None,
    };
    let mut w = value - t.value;
    if t.kind.is_angle() {
        w = wrap(w);
    }
    row.set_misclosure(&Vector3::new(w, 0.0, 0.0));
    // Accumulate per eliminated point and per reduced column: a station may appear twice.
    let mut jp: Option<(usize, RowVector3<f64>)> = None;
    let mut cols: Vec<(usize, f64)> = Vec::new();
    for (loc, g) in &terms {
        if let Some(u) = loc.eliminated {
            match &mut jp {
                Some((v, acc)) if *v == u => *acc += g,
                Some(_) => return None, // two eliminated points: the layout moves them (params.rs)
                None => jp = Some((u, *g)),
            }
        }
        for (c, block) in &loc.blocks {
            let d = g * block;
            for a in 0..3 {
                match cols.iter_mut().find(|(col, _)| *col == c + a) {
                    Some((_, v)) => *v += d[a],
                    None => cols.push((c + a, d[a])),
                }
            }
        }
    }
    if let Some((u, g)) = jp {
        let mut b = Matrix3::zeros();
        b.set_row(0, &g);
        row.set_point_jacobian(u, &b);
    }
    for (c, v) in cols {
        let mut b = Matrix3::zeros();
        b[(0, 0)] = v;
        row.add_block(c, &b, 1);
    }
    Some(row)
}

#[cfg(test)]
mod tests {
    //! Jacobians of every kind against central differences (bundle.md §3, §10.7), with stations that are
    //! eliminated points, reduced points and perspective centres with an estimated lever arm.

    use nalgebra::{Matrix3, Vector3};

    use super::linearise;
    use crate::camera::Interior;
    use crate::frames::MappingFrame;
    use crate::params::Layout;
    use crate::problem::{
        Camera, Network, Photo, Point, Role, Station, TerrestrialKind, TerrestrialObservation,
    };
    use crate::rotation;

    fn point(id: &str, x: Vector3<f64>) -> Point {
        Point {
            id: id.into(),
            role: Role::Tie,
            position: x,
            prior: None,
            fixed: false,
            known: None,
            active: true,
        }
    }

    fn network(frame: MappingFrame, kind: TerrestrialKind) -> Network {
        let mut cam = Camera::fixed("c", Interior::ideal(1000.0, 500.0, 400.0));
        cam.lever_arm = Vector3::new(0.02, 0.45, -0.1);
        cam.estimate_lever_arm = true;
        let origin = match frame {
            MappingFrame::Ecef => crate::geodesy::geodetic_to_ecef_rad(0.9, -2.0, 1100.0),
            MappingFrame::LocalLevel { .. } | MappingFrame::Local => Vector3::zeros(),
        };
        let photo = Photo {
            id: "p".into(),
            camera: 0,
            position: origin + Vector3::new(1.0, 2.0, 1.5),
            rotation: rotation::nominal_mount() * rotation::exp(&Vector3::new(0.1, -0.2, 0.3)),
            gps: None,
            attitude: None,
            active: true,
        };
        let mut points = vec![
            point("a", origin + Vector3::new(20.0, 30.0, 2.0)),
            point("b", origin + Vector3::new(-15.0, 25.0, -1.0)),
            point("c", origin + Vector3::new(5.0, -12.0, 4.0)),
            point("d", origin + Vector3::new(-30.0, -5.0, 0.5)),
        ];
        points[3].fixed = true;
        let l = frame.local_level_to_mapping(&points[0].position);
        let obs = |station, target, backsight| TerrestrialObservation {
            kind,
            station,
            target,
            backsight,
            value: 0.3,
            sigma: 0.01,
            hi: 1.5,
            ht: 1.3,
            local_level_to_mapping: l,
            origin: "test".into(),
            active: true,
        };
        // The backsight is a fixed point: it adds no unknowns.
        let backsight = (kind == TerrestrialKind::HzAngle).then_some(Station::Point(3));
        let terrestrial = vec![
            // Two unknown points: both move into the reduced system.
            obs(Station::Point(0), Some(Station::Point(1)), backsight),
            // A perspective centre and one point: the point stays eliminated.
            obs(Station::Photo(0), Some(Station::Point(2)), backsight),
        ];
        Network {
            frame,
            cameras: vec![cam],
            photos: vec![photo],
            points,
            image: vec![],
            terrestrial,
            gnss_offsets: Vec::new(),
        }
    }

    fn perturb(net: &mut Network, layout: &Layout, col: usize, h: f64) {
        for (j, c) in layout.reduced_point.iter().enumerate() {
            if let Some(c) = *c
                && (c..c + 3).contains(&col)
            {
                net.points[j].position[col - c] += h;
            }
        }
        if let Some(c) = layout.photo_position[0]
            && (c..c + 3).contains(&col)
        {
            net.photos[0].position[col - c] += h;
        }
        if let Some(c) = layout.photo_rotation[0]
            && (c..c + 3).contains(&col)
        {
            let r = net.photos[0].rotation;
            net.photos[0].rotation = r * rotation::exp(&(Vector3::ith(col - c, 1.0) * h));
        }
        if let Some(c) = layout.lever_arm[0]
            && (c..c + 3).contains(&col)
        {
            net.cameras[0].lever_arm[col - c] += h;
        }
    }

    #[test]
    fn jacobians_match_central_differences_for_every_kind() {
        let kinds = [
            TerrestrialKind::SlopeDistance,
            TerrestrialKind::HzDistance,
            TerrestrialKind::HeightDiff,
            TerrestrialKind::Azimuth,
            TerrestrialKind::HzAngle,
            TerrestrialKind::VerticalAngle,
            TerrestrialKind::ZenithAngle,
            TerrestrialKind::CoordDiff(0),
            TerrestrialKind::CoordDiff(1),
            TerrestrialKind::CoordDiff(2),
            TerrestrialKind::Height,
        ];
        let frames = [
            MappingFrame::LocalLevel {
                lat: 0.9,
                lon: -2.0,
                h: 1100.0,
            },
            MappingFrame::Ecef,
        ];
        for frame in frames {
            for kind in kinds {
                let net = network(frame.clone(), kind);
                let layout = Layout::new(&net);
                assert!(layout.reduced_point[0].is_some() && layout.reduced_point[1].is_some());
                assert!(layout.point[2].is_some(), "point c stays eliminated");
                for k in 0..net.terrestrial.len() {
                    let row = linearise(&net, &layout, k).expect("row");
                    // ECEF coordinates are ~6e6 m: a larger step keeps the rounding of the differences
                    // (1e-9 m) below the tolerance; the truncation error stays at ~h²/40 m.
                    let h = if frame == MappingFrame::Ecef {
                        1e-3
                    } else {
                        1e-6
                    };
                    for col in 0..layout.n2 {
                        let f = |t: f64| {
                            let mut n = net.clone();
                            perturb(&mut n, &layout, col, t);
                            linearise(&n, &layout, k).expect("row").w[0]
                        };
                        let num = (f(h) - f(-h)) / (2.0 * h);
                        let ana = row
                            .cols
                            .iter()
                            .position(|&c| c == col)
                            .map_or(0.0, |x| row.j2[x][0]);
                        assert!(
                            (num - ana).abs() <= 1e-6 * (1.0 + ana.abs()),
                            "{kind:?} obs {k} col {} ({frame:?}): numeric {num} analytic {ana}",
                            layout.names[col]
                        );
                    }
                    if let Some(u) = row.point {
                        let j = layout.unknown_points[u];
                        for a in 0..3 {
                            let f = |t: f64| {
                                let mut n = net.clone();
                                n.points[j].position[a] += t;
                                linearise(&n, &layout, k).expect("row").w[0]
                            };
                            let num = (f(h) - f(-h)) / (2.0 * h);
                            let ana = row.jp[(0, a)];
                            assert!(
                                (num - ana).abs() <= 1e-6 * (1.0 + ana.abs()),
                                "{kind:?} obs {k} point axis {a}: numeric {num} analytic {ana}"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn predicted_values_of_a_known_geometry() {
        // Station at the origin of a local level, target 30 m north, 40 m east, 5 m up; hi = ht.
        let frame = MappingFrame::LocalLevel {
            lat: 0.0,
            lon: 0.0,
            h: 0.0,
        };
        let mut net = network(frame, TerrestrialKind::SlopeDistance);
        net.points[0].position = Vector3::zeros();
        net.points[1].position = Vector3::new(40.0, 30.0, 5.0);
        net.points[2].position = Vector3::new(0.0, 10.0, 0.0);
        let mut t = net.terrestrial[0].clone();
        t.local_level_to_mapping = Matrix3::identity();
        t.hi = 0.0;
        t.ht = 0.0;
        let at = |kind| {
            let mut o = t.clone();
            o.kind = kind;
            o.backsight = Some(Station::Point(2));
            super::predicted(&net, &o)
        };
        assert!((at(TerrestrialKind::SlopeDistance) - 2525f64.sqrt()).abs() < 1e-12);
        assert!((at(TerrestrialKind::HzDistance) - 50.0).abs() < 1e-12);
        assert!((at(TerrestrialKind::HeightDiff) - 5.0).abs() < 1e-12);
        let az = (40f64).atan2(30.0);
        assert!((at(TerrestrialKind::Azimuth) - az).abs() < 1e-12);
        assert!(
            (at(TerrestrialKind::HzAngle) - az).abs() < 1e-12,
            "backsight due north"
        );
        assert!((at(TerrestrialKind::VerticalAngle) - (0.1f64).atan()).abs() < 1e-12);
        assert!(
            (at(TerrestrialKind::ZenithAngle) - (std::f64::consts::FRAC_PI_2 - 0.1f64.atan()))
                .abs()
                < 1e-12
        );
        assert!((at(TerrestrialKind::CoordDiff(0)) - 40.0).abs() < 1e-12);
    }
}
