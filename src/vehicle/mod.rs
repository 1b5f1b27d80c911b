//! The vehicle under the pantographs: car bodies on their secondary suspension, excited by the
//! vertical track irregularity through the bogies, carrying the pantographs on the roof.
//! No FMI here: the TrainBody FMU ([`crate::fmu::train_body`]) and the in-process coupled run
//! ([`crate::sim::run`]) both drive [`CarBody`].
pub mod body;
pub mod track;

pub use body::{CarBody, CarBodySpec, MAX_MOUNTS};
pub use track::TrackProfile;

use serde::{Deserialize, Serialize};

/// What carries the pantographs in a coupled run: one car body per pantograph, all alike, on
/// the same track. JSON keys (all optional): the car body's ([`CarBodySpec`]),
/// `pantograph_position_m` (where the pantograph stands along its car, + forward),
/// `irregularity_std_m` (the built-in profile's standard deviation; 0 for a level track) and
/// `irregularity_file` (a CSV `x_m,z_m` instead of the built-in profile).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainBodySpec {
    #[serde(flatten)]
    pub car: CarBodySpec,
    pub pantograph_position_m: f64,
    pub irregularity_std_m: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub irregularity_file: Option<String>,
}

/// Default position of a pantograph along its car: 8 m behind the centre (over the rear
/// bogie's end of the body), m.
pub const DEFAULT_PANTOGRAPH_POSITION_M: f64 = -8.0;

impl Default for TrainBodySpec {
    fn default() -> Self {
        TrainBodySpec {
            car: CarBodySpec::default(),
            pantograph_position_m: DEFAULT_PANTOGRAPH_POSITION_M,
            irregularity_std_m: track::DEFAULT_STD_M,
            irregularity_file: None,
        }
    }
}

impl TrainBodySpec {
    /// The track profile: the CSV file if one is named, else the built-in one.
    pub fn track(&self) -> Result<TrackProfile, String> {
        match &self.irregularity_file {
            Some(p) => {
                use crate::limits::{read_text_file, FileKind, MAX_INPUT_FILE_BYTES};
                let what = "train_body.irregularity_file";
                let text = read_text_file(std::path::Path::new(p), what, FileKind::RegularOrPipe, MAX_INPUT_FILE_BYTES)?;
                TrackProfile::from_csv_str(&text).map_err(|e| format!("{what} {p:?}: {e}"))
            }
            None => TrackProfile::builtin(self.irregularity_std_m).map_err(|e| format!("train_body.irregularity_std_m: {e}")),
        }
    }
}
