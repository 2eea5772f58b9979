//! The settings of a continuation, declared once: their names (the CLI's flags, the Python
//! keywords, run.toml's keys), defaults and checks.

use super::branch::ContinuationOptions;
use super::corrector::CorrectorOptions;
use super::variational::FlowOptions;
use serde::{Deserialize, Serialize};
use wormgear::error::{Error, Result};
use wormgear::ode::Method;

/// A continuation's settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContinuationSettings {
    /// Period doublings are followed onto the branch of twice the period up to this period.
    pub max_period: u32,
    /// The orbits' flow (DOP853): relative and absolute tolerance, the monodromy with it.
    pub orbit_rtol: f64,
    pub orbit_atol: f64,
    /// Newton converges when |G|∞ ≤ this · max(1, |y|∞).
    pub newton_tolerance: f64,
    /// Arclength steps in the scaled unknowns (the state, and the parameter over the
    /// interval's length): the first, the smallest and the largest.
    pub step: f64,
    pub min_step: f64,
    pub max_step: f64,
    /// Points per branch at the most.
    pub max_points: usize,
    /// Special points are refined until the parameter is bracketed to this fraction of the
    /// interval.
    pub refine_tolerance: f64,
}

impl Default for ContinuationSettings {
    fn default() -> Self {
        let c = ContinuationOptions::default();
        let f = FlowOptions::default();
        Self {
            max_period: c.max_period,
            orbit_rtol: f.rtol,
            orbit_atol: f.atol,
            newton_tolerance: c.corrector.tolerance,
            step: c.ds_initial,
            min_step: c.ds_min,
            max_step: c.ds_max,
            max_points: c.max_points,
            refine_tolerance: c.refine_tolerance,
        }
    }
}

fn bad(field: &'static str, reason: &str) -> Error {
    Error::InvalidOption {
        field,
        reason: reason.into(),
    }
}

/// The settings by name (the Python keywords and run.toml's keys; the CLI's flags with `-`
/// for `_`), each with what it does.
pub const SETTINGS: [(&str, &str); 9] = [
    (
        "max_period",
        "period doublings are followed onto the branch of twice the period up to this period",
    ),
    (
        "orbit_rtol",
        "relative tolerance of the orbits' flow (DOP853) and their monodromy",
    ),
    ("orbit_atol", "absolute tolerance of the orbits' flow, in units of b_c"),
    ("newton_tolerance", "Newton converges when |G| <= this * max(1, |y|)"),
    ("step", "the first arclength step, in the scaled unknowns"),
    ("min_step", "the smallest arclength step"),
    ("max_step", "the largest arclength step"),
    ("max_points", "orbits per branch at the most"),
    (
        "refine_tolerance",
        "special points are bracketed to this fraction of the interval",
    ),
];

/// The settings' names.
pub fn names() -> String {
    SETTINGS.map(|s| s.0).join(", ")
}

impl ContinuationSettings {
    /// The setting `name`'s value as text (None: no such setting).
    pub fn value(&self, name: &str) -> Option<String> {
        Some(match name {
            "max_period" => self.max_period.to_string(),
            "max_points" => self.max_points.to_string(),
            "orbit_rtol" => format!("{:e}", self.orbit_rtol),
            "orbit_atol" => format!("{:e}", self.orbit_atol),
            "newton_tolerance" => format!("{:e}", self.newton_tolerance),
            "step" => self.step.to_string(),
            "min_step" => format!("{:e}", self.min_step),
            "max_step" => self.max_step.to_string(),
            "refine_tolerance" => format!("{:e}", self.refine_tolerance),
            _ => return None,
        })
    }

    /// Sets the setting `name` from its text (a number; a count for `max_period` and
    /// `max_points`). The values are checked by [`ContinuationSettings::options`].
    pub fn set(&mut self, name: &str, text: &str) -> Result<()> {
        let real = |field: &'static str| {
            text.trim()
                .parse::<f64>()
                .map_err(|_| bad(field, &format!("`{text}` is not a number")))
        };
        let count = |field: &'static str| {
            text.trim()
                .parse::<u64>()
                .map_err(|_| bad(field, &format!("`{text}` is not a count")))
        };
        match name {
            "max_period" => self.max_period = u32::try_from(count("max_period")?).unwrap_or(u32::MAX),
            "max_points" => self.max_points = usize::try_from(count("max_points")?).unwrap_or(usize::MAX),
            "orbit_rtol" => self.orbit_rtol = real("orbit_rtol")?,
            "orbit_atol" => self.orbit_atol = real("orbit_atol")?,
            "newton_tolerance" => self.newton_tolerance = real("newton_tolerance")?,
            "step" => self.step = real("step")?,
            "min_step" => self.min_step = real("min_step")?,
            "max_step" => self.max_step = real("max_step")?,
            "refine_tolerance" => self.refine_tolerance = real("refine_tolerance")?,
            _ => {
                return Err(bad(
                    "settings",
                    &format!("unknown continuation setting `{name}`; they are {}", names()),
                ));
            }
        }
        Ok(())
    }

    /// The library's options, or which setting is wrong.
    pub fn options(&self) -> Result<(FlowOptions, ContinuationOptions)> {
        let positive = |field: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(bad(field, "must be finite and > 0"))
            }
        };
        positive("orbit_rtol", self.orbit_rtol)?;
        positive("orbit_atol", self.orbit_atol)?;
        positive("newton_tolerance", self.newton_tolerance)?;
        positive("step", self.step)?;
        positive("min_step", self.min_step)?;
        positive("max_step", self.max_step)?;
        positive("refine_tolerance", self.refine_tolerance)?;
        if !(self.min_step <= self.step && self.step <= self.max_step) {
            return Err(bad("step", "must lie between min_step and max_step"));
        }
        if self.orbit_rtol < 1e-14 {
            return Err(bad("orbit_rtol", "must be >= 1e-14 (below, rounding dominates)"));
        }
        if self.max_points < 2 {
            return Err(bad("max_points", "must be >= 2"));
        }
        if !(1..=64).contains(&self.max_period) {
            return Err(bad("max_period", "must be in 1..=64"));
        }
        let flow = FlowOptions {
            rtol: self.orbit_rtol,
            atol: self.orbit_atol,
            method: Method::Dop853,
            ..FlowOptions::default()
        };
        let options = ContinuationOptions {
            corrector: CorrectorOptions {
                tolerance: self.newton_tolerance,
                ..CorrectorOptions::default()
            },
            ds_initial: self.step,
            ds_min: self.min_step,
            ds_max: self.max_step,
            max_points: self.max_points,
            refine_tolerance: self.refine_tolerance,
            max_period: self.max_period,
        };
        Ok((flow, options))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_setting_reads_back_what_it_is_set_to_and_unknown_names_are_refused() {
        let defaults = ContinuationSettings::default();
        let mut s = ContinuationSettings {
            max_period: 1,
            max_points: 2,
            orbit_rtol: 1.0,
            orbit_atol: 1.0,
            newton_tolerance: 1.0,
            step: 1.0,
            min_step: 1.0,
            max_step: 1.0,
            refine_tolerance: 1.0,
        };
        for (name, _) in SETTINGS {
            s.set(name, &defaults.value(name).unwrap()).unwrap();
        }
        assert_eq!(s, defaults);
        assert!(s.value("rtol").is_none());
        assert!(s.set("rtol", "1e-9").is_err());
        assert!(s.set("max_period", "2.5").is_err());
        assert!(s.set("step", "x").is_err());
    }
}
