//! The worm-gear FMU's Model Exchange half: which interface an instance serves ([`Mode`]),
//! and under Model Exchange the point the importer's solver is at ([`ExchangeRun`]): the
//! slave's values and outputs are read from it, its derivatives and event indicators come
//! from [`crate::me_point::Exchange`], and the contact modes switch in event mode (counting
//! impacts as Co-Simulation does: an entry into flank contact). The slave (`slave.rs`) holds
//! a [`Mode`] and calls it; nothing here knows the slave.

use crate::error::{Error, Result};
use crate::me_point::{Exchange, INDICATORS, STATES};
use crate::modes::Contact;
use crate::outputs::SiOutputs;
use crate::params::{Excitation, Params};
use crate::si_simulation::{Nominal, si_outputs};
use fmi::model::EventUpdate;

/// The point the importer's solver is at, and the model there.
#[derive(Clone, Debug)]
pub struct ExchangeRun {
    pub me: Exchange,
    pub t: f64,
    pub x: [f64; STATES],
    pub impacts: u64,
}

impl ExchangeRun {
    /// At the static equilibrium of `params` at `t_start`.
    pub fn new(params: &Params, t_start: f64) -> Result<Self> {
        let me = Exchange::new(params, t_start)?;
        let x = me.initial_states();
        Ok(ExchangeRun {
            me,
            t: t_start,
            x,
            impacts: 0,
        })
    }

    pub fn write(&self, w: &mut crate::codec::Writer) {
        self.me.write(w);
        w.f64(self.t);
        for v in self.x {
            w.f64(v);
        }
        w.u64(self.impacts);
    }

    /// Reads what [`write`](Self::write) wrote, every value checked (finite time and states,
    /// valid modes).
    pub fn read(r: &mut crate::codec::Reader, params: &Params, t_start: f64) -> Result<Self> {
        let me = Exchange::read(r, params, t_start)?;
        let t = r.finite()?;
        let mut x = [0.0; STATES];
        for v in &mut x {
            *v = r.finite()?;
        }
        let impacts = r.u64()?;
        Ok(ExchangeRun { me, t, x, impacts })
    }

    pub fn outputs(&self, params: &Params) -> SiOutputs {
        let (tau, y) = self.me.point(self.t, &self.x);
        let nominal = match params.excitation {
            // The anchor's nominal rotation: φ0 = ω0 τ at the start speed.
            Excitation::ShaftAngle => Nominal::Shaft {
                speed: params.initial_worm_speed,
                phase: self.me.model().phase(tau),
            },
            Excitation::PrescribedFrequency => Nominal::Prescribed,
        };
        si_outputs(self.me.model(), params, (tau, &y), self.t, self.impacts, nominal)
    }

    pub fn derivatives(&self) -> [f64; STATES] {
        let mut dx = [0.0; STATES];
        self.me.derivatives(self.t, &self.x, &mut dx);
        dx
    }

    /// Event mode: switches the contact modes; an entry into flank contact is an impact.
    pub fn update(&mut self) -> EventUpdate {
        let before = self.me.modes().0[0];
        self.me.update_modes(self.t, &self.x);
        let after = self.me.modes().0[0];
        if after != before && matches!(after, Contact::DriveSide | Contact::BackSide) {
            self.impacts += 1;
        }
        EventUpdate::default()
    }
}

const NOT_INITIALIZED: &str = "the model is built on entering initialization mode";

/// Which interface an instance serves: Co-Simulation (the FMU's own solver steps), or Model
/// Exchange, where the importer integrates and the point it is at exists from
/// initialization mode on.
#[derive(Clone, Debug, Default)]
pub enum Mode {
    #[default]
    CoSimulation,
    /// Boxed: the point is large, and a Co-Simulation slave should not carry its room.
    ModelExchange(Option<Box<ExchangeRun>>),
}

impl Mode {
    /// The importer's point, once built (Model Exchange from initialization mode on).
    pub fn point(&self) -> Option<&ExchangeRun> {
        match self {
            Mode::ModelExchange(Some(run)) => Some(&**run),
            _ => None,
        }
    }

    /// The running point, or before initialization (and in an Error state reached before it)
    /// the equilibrium `params` give at `t_start`, not kept: a getter changes nothing.
    pub fn run(&self, params: &Params, t_start: f64) -> std::result::Result<std::borrow::Cow<'_, ExchangeRun>, String> {
        match self.point() {
            Some(r) => Ok(std::borrow::Cow::Borrowed(r)),
            None => ExchangeRun::new(params, t_start)
                .map(std::borrow::Cow::Owned)
                .map_err(|e| e.to_string()),
        }
    }

    /// The running point, to move (the importer's time and states, event mode).
    pub fn run_mut(&mut self) -> std::result::Result<&mut ExchangeRun, String> {
        match self {
            Mode::ModelExchange(Some(run)) => Ok(run),
            _ => Err(NOT_INITIALIZED.to_string()),
        }
    }

    /// Builds the Model Exchange point from `params` (entering and leaving initialization:
    /// the equilibrium of the parameters set by then); nothing under Co-Simulation.
    pub fn build(&mut self, params: &Params, t_start: f64) -> Result<()> {
        if let Mode::ModelExchange(run) = self {
            *run = Some(Box::new(ExchangeRun::new(params, t_start)?));
        }
        Ok(())
    }

    /// New parameters `params` in place of `old` (all or nothing). While running (inputs,
    /// tunables) the model takes them at the current point, keeping the mesh phase
    /// continuous. While configuring the point is rebuilt: it is the equilibrium of the values
    /// set so far, so that its states, and a state saved there, agree with the parameters.
    pub fn set_params(&mut self, old: &Params, params: &Params, configuring: bool, t_start: f64) -> Result<()> {
        let Mode::ModelExchange(Some(run)) = self else {
            return Ok(());
        };
        if configuring {
            **run = ExchangeRun::new(params, t_start)?;
            return Ok(());
        }
        if run.me.model().excitation() == Excitation::ShaftAngle
            && params.worm_speed.to_bits() != old.worm_speed.to_bits()
        {
            return Err(Error::InvalidArgument(
                "in shaft-angle mode the worm's speed is a state: worm_speed is the prescribed-frequency mode's input"
                    .into(),
            ));
        }
        let mut next = (**run).clone();
        next.me.set_params(params, next.t)?;
        **run = next;
        Ok(())
    }

    /// The outputs at the importer's point (None: none yet, or Co-Simulation).
    pub fn outputs(&self, params: &Params) -> Option<SiOutputs> {
        self.point().map(|r| r.outputs(params))
    }

    /// The accelerations at the importer's point.
    pub fn accelerations(&self) -> Option<[f64; 8]> {
        self.point().map(|r| {
            let dx = r.derivatives();
            std::array::from_fn(|k| dx[8 + k])
        })
    }

    /// The event indicators at the importer's point.
    pub fn indicators(&self) -> Option<[f64; INDICATORS]> {
        self.point().map(|r| {
            let mut z = [0.0; INDICATORS];
            r.me.event_indicators(r.t, &r.x, &mut z);
            z
        })
    }

    /// The interface's flag and the point, as a saved state holds them.
    pub fn write(&self, w: &mut crate::codec::Writer) {
        w.bool(matches!(self, Mode::ModelExchange(_)));
        w.bool(self.point().is_some());
        if let Some(run) = self.point() {
            run.write(w);
        }
    }

    /// Reads what [`write`](Self::write) wrote; the point must be there exactly when
    /// `has_model` (from initialization mode on) under Model Exchange.
    pub fn read(r: &mut crate::codec::Reader, params: &Params, t_start: f64, has_model: bool) -> Result<Self> {
        let model_exchange = r.bool()?;
        let run = if r.bool()? {
            Some(Box::new(ExchangeRun::read(r, params, t_start)?))
        } else {
            None
        };
        // The point exists from initialization mode on, and for Model Exchange only.
        if run.is_some() != (model_exchange && has_model) {
            return Err(crate::codec::invalid(
                "the serialized state's Model Exchange point does not match its FMI state",
            ));
        }
        Ok(if model_exchange {
            Mode::ModelExchange(run)
        } else {
            Mode::CoSimulation
        })
    }
}
