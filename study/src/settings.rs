//! The settings of a sweep, declared once: their names, defaults and help ([`SETTINGS`]).
//! The CLI's flags (`--transient 300`), the Python keywords (`transient=300`), the Python
//! stubs, run.toml and the map spec (`transient = 300`) all use these names, defaults and
//! texts, and [`SweepSettings::options`] is the one conversion into what the sweeps run.

use wormgear::error::{Error, Result};
use wormgear::ode::Method;
use wormgear::settle::{LyapunovMode, PointOptions, Settling};
use wormgear::simulation::SimOptions;

/// One setting: its name, its default as the CLI and Python show it, its help, and its
/// choices (empty: a number).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Setting {
    pub name: &'static str,
    pub default: &'static str,
    pub help: &'static str,
    pub choices: &'static [&'static str],
}

/// Every sweep setting, in the order the CLI's help and the files list them.
pub const SETTINGS: &[Setting] = &[
    Setting {
        name: "rtol",
        default: "1e-7",
        help: "Relative tolerance of the solver",
        choices: &[],
    },
    Setting {
        name: "atol",
        default: "rtol / 100",
        help: "Absolute tolerance of the solver (units of b_c)",
        choices: &[],
    },
    Setting {
        name: "method",
        default: "auto",
        help: "The Runge-Kutta pair: auto (DOP853 below rtol 3e-9, where it is cheaper; else Dormand-Prince 5(4)), dopri5 or dop853",
        choices: &["auto", "dopri5", "dop853"],
    },
    Setting {
        name: "settling",
        default: "adaptive",
        help: "adaptive (each point runs until its answer is known) or fixed (exactly --transient then --record periods)",
        choices: &["adaptive", "fixed"],
    },
    Setting {
        name: "transient",
        default: "300",
        help: "Most forcing periods of transient per point (adaptive: it ends when the Poincare section has settled, or here unless it is visibly converging; a transient far from any recurrence is recorded after a third of this; fixed: exactly this many). Doubled for a start from equilibrium",
        choices: &[],
    },
    Setting {
        name: "transient_converging",
        default: "1500",
        help: "Most forcing periods of transient for a point whose section is visibly converging (a slow spiral towards an orbit near a bifurcation); adaptive settling only",
        choices: &[],
    },
    Setting {
        name: "record",
        default: "400",
        help: "Most forcing periods recorded per point (adaptive: until the period is confirmed or chaos is established; fixed: exactly this many)",
        choices: &[],
    },
    Setting {
        name: "lyapunov",
        default: "auto",
        help: "When the Lyapunov twin runs: auto (only where no period settled, where it decides chaos), always, or never",
        choices: &["auto", "always", "never"],
    },
];

/// The setting called `name`.
pub fn setting(name: &str) -> &'static Setting {
    SETTINGS
        .iter()
        .find(|s| s.name == name)
        .unwrap_or_else(|| panic!("`{name}` is not a sweep setting"))
}

/// The options of a sweep as its points run them.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepOptions {
    pub point: PointOptions,
    /// Contiguous chunks per branch: 1 is one seamless continuation (the default); more run
    /// in parallel and restart from the static equilibrium at each seam.
    pub chunks: usize,
}

impl Default for SweepOptions {
    fn default() -> Self {
        Self {
            point: PointOptions {
                sim: SimOptions {
                    rtol: SweepSettings::RTOL,
                    atol: 1e-9,
                    record_events: false,
                    ..Default::default()
                },
                ..PointOptions::default()
            },
            chunks: 1,
        }
    }
}

/// The settings a user gives a sweep, one field per entry of [`SETTINGS`] (one conversion
/// into [`SweepOptions`] for the CLI and Python, so that they run the same numbers). As
/// TOML (run.toml, map.toml) each field is a key of its table, by the same name.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SweepSettings {
    /// None: [`SweepSettings::RTOL`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rtol: Option<f64>,
    /// None: rtol / 100 (units of b_c).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub atol: Option<f64>,
    /// None: DOP853 below [`wormgear::simulation::DOP853_BELOW_RTOL`], else Dormand-Prince 5(4).
    #[serde(with = "method_choice")]
    pub method: Option<Method>,
    pub settling: Settling,
    /// Most transient periods (adaptive), or exactly this many (fixed).
    pub transient: u32,
    /// Most transient periods of a visibly converging point (adaptive only).
    pub transient_converging: u32,
    /// Most record periods (adaptive), or exactly this many (fixed).
    pub record: u32,
    pub lyapunov: LyapunovMode,
}

impl Default for SweepSettings {
    fn default() -> Self {
        let default = |name: &str| setting(name).default;
        let count = |name: &str| default(name).parse().expect("a count's default is a number");
        Self {
            rtol: None,
            atol: None,
            method: None,
            settling: Settling::from_name(default("settling")).expect("a valid default"),
            transient: count("transient"),
            transient_converging: count("transient_converging"),
            record: count("record"),
            lyapunov: LyapunovMode::from_name(default("lyapunov")).expect("a valid default"),
        }
    }
}

impl SweepSettings {
    /// The default relative tolerance of sweeps (the `rtol` row of [`SETTINGS`]).
    pub const RTOL: f64 = 1e-7;

    /// Sets the setting `name` from its text (a CLI flag's or a file's value): the error
    /// names the setting and says what it takes.
    pub fn set(&mut self, name: &str, value: &str) -> Result<()> {
        let field = SETTINGS
            .iter()
            .find(|s| s.name == name)
            .ok_or_else(|| Error::InvalidOption {
                field: "settings",
                reason: format!("`{name}` is not a sweep setting; they are {}", names()),
            })?
            .name;
        let bad = |what: &str| Error::InvalidOption {
            field,
            reason: format!("`{value}` is not {what}"),
        };
        let number = || value.trim().parse::<f64>().map_err(|_| bad("a number"));
        let count = || value.trim().parse::<u32>().map_err(|_| bad("a count"));
        match field {
            "rtol" => self.rtol = Some(number()?),
            "atol" => self.atol = Some(number()?),
            "method" => self.method = Method::choice(value)?,
            "settling" => self.settling = Settling::from_name(value)?,
            "transient" => self.transient = count()?,
            "transient_converging" => self.transient_converging = count()?,
            "record" => self.record = count()?,
            _ => self.lyapunov = LyapunovMode::from_name(value)?,
        }
        Ok(())
    }

    /// Every setting that is set, as (name, value text) in the order of [`SETTINGS`]:
    /// [`SweepSettings::set`] reads each back to the same value (numbers to the bit).
    pub fn pairs(&self) -> Vec<(&'static str, String)> {
        let mut out = Vec::new();
        if let Some(r) = self.rtol {
            out.push(("rtol", format!("{r:?}")));
        }
        if let Some(a) = self.atol {
            out.push(("atol", format!("{a:?}")));
        }
        out.push(("method", Method::choice_name(self.method).to_string()));
        out.push(("settling", self.settling.name().to_string()));
        out.push(("transient", self.transient.to_string()));
        out.push(("transient_converging", self.transient_converging.to_string()));
        out.push(("record", self.record.to_string()));
        out.push(("lyapunov", self.lyapunov.name().to_string()));
        out
    }

    /// The options of a sweep in one seamless continuation per branch (`chunks` = 1).
    pub fn options(&self) -> Result<SweepOptions> {
        let (rtol, atol) = wormgear::simulation::tolerances(self.rtol, self.atol, Self::RTOL)?;
        let mut base = SweepOptions::default().point;
        base.sim.rtol = rtol;
        base.sim.atol = atol;
        base.sim.method = self.method;
        if self.record < 2 {
            return Err(Error::InvalidOption {
                field: "record",
                reason: format!("{} must be >= 2", self.record),
            });
        }
        let mut point = match self.settling {
            Settling::Fixed => PointOptions {
                sim: base.sim.clone(),
                ..PointOptions::fixed(self.transient, self.record)
            },
            Settling::Adaptive => {
                if self.transient_converging < self.transient {
                    return Err(Error::InvalidOption {
                        field: "transient_converging",
                        reason: format!(
                            "{} must be >= transient ({})",
                            self.transient_converging, self.transient
                        ),
                    });
                }
                PointOptions {
                    transient_max: self.transient,
                    transient_converging_max: self.transient_converging,
                    chaotic_transient: self.transient / 3,
                    record_max: self.record,
                    record_min: base.record_min.min(self.record),
                    ..base
                }
            }
        };
        point.lyapunov = self.lyapunov;
        point.validate()?;
        Ok(SweepOptions { point, chunks: 1 })
    }
}

/// A method choice by its name ("auto", "dopri5", "dop853": [`Method::choice`]).
mod method_choice {
    use serde::{Deserialize, Deserializer, Serializer};
    use wormgear::ode::Method;

    pub fn serialize<S: Serializer>(m: &Option<Method>, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(Method::choice_name(*m))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Method>, D::Error> {
        let name = String::deserialize(d)?;
        Method::choice(&name).map_err(serde::de::Error::custom)
    }
}

/// The settings' names, for messages.
pub fn names() -> String {
    SETTINGS.iter().map(|s| s.name).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_holds_the_library_defaults_and_every_setting_round_trips_through_its_text() {
        let p = PointOptions::default();
        let d = SweepSettings::default();
        assert_eq!(
            (d.transient, d.transient_converging, d.record),
            (p.transient_max, p.transient_converging_max, p.record_max)
        );
        assert_eq!(setting("rtol").default.parse::<f64>().unwrap(), SweepSettings::RTOL);
        assert!(
            setting("method")
                .help
                .contains(&format!("{:e}", wormgear::simulation::DOP853_BELOW_RTOL))
        );
        let s = SweepSettings {
            rtol: Some(0.1 + 0.2),
            atol: Some(1.0 / 3.0),
            method: Some(Method::Dop853),
            settling: Settling::Fixed,
            transient: 7,
            transient_converging: 9,
            record: 11,
            lyapunov: LyapunovMode::Never,
        };
        let mut back = SweepSettings::default();
        for (name, value) in s.pairs() {
            back.set(name, &value).unwrap();
        }
        assert_eq!(back, s);
        let names: Vec<&str> = s.pairs().iter().map(|p| p.0).collect();
        assert_eq!(names, SETTINGS.iter().map(|s| s.name).collect::<Vec<_>>());
        for s in SETTINGS {
            for c in s.choices {
                SweepSettings::default().set(s.name, c).unwrap();
            }
        }
        let e = SweepSettings::default().set("transient", "many").unwrap_err();
        assert!(matches!(e, Error::InvalidOption { field: "transient", .. }), "{e}");
        assert!(SweepSettings::default().set("tolerance", "1").is_err());
        // As TOML, by the same names, to the bit.
        let text = toml::to_string(&s).unwrap();
        let keys: Vec<&str> = text
            .lines()
            .filter_map(|l| l.split_once(" = "))
            .map(|(k, _)| k)
            .collect();
        assert_eq!(keys, names);
        assert_eq!(toml::from_str::<SweepSettings>(&text).unwrap(), s);
    }
}
