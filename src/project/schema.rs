//! The project file schema (bundle.md §8); the camera file is `camera_file.rs`. Unknown keys are errors
//! (`deny_unknown_fields`); the `toml` crate reports them with line and column.

use std::collections::BTreeMap;

use serde::Deserialize;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProjectFile {
    pub project: ProjectSection,
    pub inputs: Inputs,
    #[serde(default)]
    pub observations: ObservationsSection,
    #[serde(default)]
    pub cameras: BTreeMap<String, CameraOverride>,
    #[serde(default)]
    pub datum: DatumSection,
    #[serde(default)]
    pub solver: SolverSection,
    #[serde(default)]
    pub quality: QualitySection,
    /// The post-processing stage's tables (postprocess.md); `adjust` does not read them.
    #[serde(default)]
    pub postprocess: Option<toml::Value>,
    /// `[attitude]` (declination, warm-up; attitude.md §4.4, §6) belongs to post-processing too, and
    /// `packmap simulate` writes it into the shared project file; `adjust` does not read it.
    #[serde(default)]
    pub attitude: Option<toml::Value>,
    /// `[rigs]` (relative orientations, bundle.md §3.5): read only to refuse it with a reason.
    #[serde(default)]
    pub rigs: Option<toml::Value>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProjectSection {
    pub name: String,
    #[serde(default = "default_frame")]
    pub frame: String,
    pub origin: Option<Origin>,
}

fn default_frame() -> String {
    "local_level".into()
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Origin {
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub h_m: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Inputs {
    pub exposures: String,
    pub measurements: String,
    pub control: Option<String>,
    pub terrestrial: Option<String>,
    pub cameras: Vec<String>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObservationsSection {
    #[serde(default)]
    pub image: ImageSection,
    #[serde(default)]
    pub gps: GpsSection,
    #[serde(default)]
    pub attitude: AttitudeSection,
    #[serde(default)]
    pub control: ControlSection,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImageSection {
    #[serde(default = "one")]
    pub sigma_px: f64,
}

impl Default for ImageSection {
    fn default() -> Self {
        ImageSection { sigma_px: 1.0 }
    }
}

fn one() -> f64 {
    1.0
}

fn yes() -> bool {
    true
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GpsSection {
    #[serde(default = "yes", rename = "use")]
    pub use_: bool,
    #[serde(default = "one")]
    pub sigma_scale: f64,
    #[serde(default = "gps_floor")]
    pub sigma_floor_m: [f64; 3],
    /// Prior σ (E, N, U) [m] of the session's GNSS offset (bundle.md §3.2); absent: no offset.
    #[serde(default)]
    pub offset_sigma_m: Option<[f64; 3]>,
}

fn gps_floor() -> [f64; 3] {
    [0.01, 0.01, 0.02]
}

impl Default for GpsSection {
    fn default() -> Self {
        GpsSection {
            use_: true,
            sigma_scale: 1.0,
            sigma_floor_m: gps_floor(),
            offset_sigma_m: None,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AttitudeSection {
    /// `observations` | `initial_values` | `off` | `omega_phi_kappa`.
    #[serde(default = "observations", rename = "use")]
    pub use_: String,
    #[serde(default = "one")]
    pub sigma_scale: f64,
    #[serde(default = "att_floor")]
    pub sigma_floor_deg: [f64; 3],
}

fn observations() -> String {
    "observations".into()
}

fn att_floor() -> [f64; 3] {
    [0.3, 0.3, 1.0]
}

impl Default for AttitudeSection {
    fn default() -> Self {
        AttitudeSection {
            use_: observations(),
            sigma_scale: 1.0,
            sigma_floor_deg: att_floor(),
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlSection {
    #[serde(default = "yes", rename = "use")]
    pub use_: bool,
}

impl Default for ControlSection {
    fn default() -> Self {
        ControlSection { use_: true }
    }
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraOverride {
    #[serde(default)]
    pub estimate: Option<EstimateOverride>,
    #[serde(default)]
    pub lever_arm: Option<FlagOverride>,
    #[serde(default)]
    pub boresight: Option<FlagOverride>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EstimateOverride {
    pub interior: Option<Vec<String>>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlagOverride {
    pub estimate: Option<bool>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DatumSection {
    #[serde(default = "auto")]
    pub kind: String,
    #[serde(default)]
    pub inner: InnerSection,
}

fn auto() -> String {
    "auto".into()
}

impl Default for DatumSection {
    fn default() -> Self {
        DatumSection {
            kind: auto(),
            inner: InnerSection::default(),
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InnerSection {
    #[serde(default = "points")]
    pub rows: String,
    #[serde(default = "auto")]
    pub components: String,
}

fn points() -> String {
    "points".into()
}

impl Default for InnerSection {
    fn default() -> Self {
        InnerSection {
            rows: points(),
            components: auto(),
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSection {
    #[serde(default = "lm")]
    pub method: String,
    #[serde(default = "auto")]
    pub linear_solver: String,
    #[serde(default = "fifty")]
    pub max_iterations: usize,
}

fn lm() -> String {
    "levenberg_marquardt".into()
}

fn fifty() -> usize {
    50
}

impl Default for SolverSection {
    fn default() -> Self {
        SolverSection {
            method: lm(),
            linear_solver: auto(),
            max_iterations: 50,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QualitySection {
    #[serde(default = "yes")]
    pub snooping: bool,
    #[serde(default = "alpha0")]
    pub alpha0: f64,
    #[serde(default = "ten")]
    pub max_rejections: usize,
    #[serde(default = "two")]
    pub min_rays: usize,
    #[serde(default = "three")]
    pub min_points_per_photo: usize,
    #[serde(default = "one")]
    pub min_intersection_angle_deg: f64,
    #[serde(default = "alpha")]
    pub global_test_alpha: f64,
    #[serde(default = "yes")]
    pub scale_covariance: bool,
    #[serde(default)]
    pub drop_unknown_references: bool,
}

fn alpha0() -> f64 {
    0.001
}
fn alpha() -> f64 {
    0.05
}
fn ten() -> usize {
    10
}
fn two() -> usize {
    2
}
fn three() -> usize {
    3
}

impl Default for QualitySection {
    fn default() -> Self {
        QualitySection {
            snooping: true,
            alpha0: alpha0(),
            max_rejections: 10,
            min_rays: 2,
            min_points_per_photo: 3,
            min_intersection_angle_deg: 1.0,
            global_test_alpha: alpha(),
            scale_covariance: true,
            drop_unknown_references: false,
        }
    }
}
