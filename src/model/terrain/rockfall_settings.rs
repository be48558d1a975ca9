//! The settings of a motion on a profile that are not the plane model's parameters: the
//! stations, the rest criterion, and the bounds of the event search.

use super::rockfall_error::RockfallError;

/// What `Rockfall` needs beyond the terrain and the model's parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct RockfallSettings {
    /// The stations' `x` (m), each a vertical line whose first crossing is recorded:
    /// any number (none is fine), each finite and inside the profile's `x` range.
    pub stations: Vec<f64>,
    /// The rest criterion's speed (m/s), finite and > 0: the rock is at rest when it
    /// sticks with the energy of its oscillation about the stick equilibrium below
    /// `m rest_speed^2 / 2` (from then on its speed stays below `rest_speed` while it
    /// sticks), or when it crosses a concave corner's bisector slower than this.
    pub rest_speed: f64,
    /// Samples of the event functions a shortest natural period `2 pi sqrt(m / max(k_n,
    /// k_t))` of the contact, >= 1: a vertex or station crossed and crossed back within
    /// less than `1/samples_per_period` of a period is not seen.
    pub samples_per_period: f64,
    /// The most sample intervals one contact piece of a step may take (a step much
    /// longer than the contact's period is refused, not searched for minutes).
    pub max_samples_per_step: u64,
    /// Handovers back and forth across one concave vertex within one shortest natural
    /// period of the contact after which the rock counts as lodged in the corner (at
    /// rest), >= 1: a rock pinned in a corner has two contacts at once, which the
    /// one-contact rule follows as ever faster handovers across the corner's bisector.
    pub corner_handovers: usize,
    /// The most events (touch-downs, separations, handovers, station crossings) in one
    /// step; past it the step is refused.
    pub max_events_per_step: usize,
}

impl Default for RockfallSettings {
    /// No stations; rest below 0.01 m/s; 8 samples a period; lodged after 32 handovers
    /// across a corner within a period; at most 10^6 sample intervals and 10^4 events a
    /// step.
    fn default() -> Self {
        RockfallSettings {
            stations: Vec::new(),
            rest_speed: 0.01,
            samples_per_period: 8.0,
            corner_handovers: 32,
            max_samples_per_step: 1_000_000,
            max_events_per_step: 10_000,
        }
    }
}

impl RockfallSettings {
    /// The settings with these stations.
    pub fn with_stations(stations: &[f64]) -> RockfallSettings {
        RockfallSettings {
            stations: stations.to_vec(),
            ..RockfallSettings::default()
        }
    }

    /// Checks the values against the profile's `x` range `[x_min, x_max]`.
    pub fn check(&self, x_min: f64, x_max: f64) -> Result<(), RockfallError> {
        for (index, &x) in self.stations.iter().enumerate() {
            if !(x >= x_min && x <= x_max) {
                return Err(RockfallError::Station {
                    index,
                    x,
                    x_min,
                    x_max,
                });
            }
        }
        let setting = |name, value: f64, requirement| {
            Err(RockfallError::Setting {
                name,
                value,
                requirement,
            })
        };
        if !(self.rest_speed > 0.0 && self.rest_speed.is_finite()) {
            return setting("rest_speed", self.rest_speed, "finite and > 0 (m/s)");
        }
        if !(self.samples_per_period >= 1.0 && self.samples_per_period.is_finite()) {
            return setting(
                "samples_per_period",
                self.samples_per_period,
                "finite and >= 1",
            );
        }
        if self.max_samples_per_step < 1 {
            return setting("max_samples_per_step", 0.0, ">= 1");
        }
        if self.corner_handovers < 1 {
            return setting("corner_handovers", 0.0, ">= 1");
        }
        if self.max_events_per_step < 1 {
            return setting("max_events_per_step", 0.0, ">= 1");
        }
        Ok(())
    }
}
