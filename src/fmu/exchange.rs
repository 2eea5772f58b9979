//! The worm-gear FMU as a Model Exchange model: the slave's values and outputs read from the
//! point the importer's solver is at, its derivatives and event indicators from
//! [`crate::exchange::Exchange`], and the contact modes switched in event mode (counting
//! impacts as Co-Simulation does: an entry into flank contact).

use super::slave::{Phase, Slave, SlaveError};
use crate::exchange::{Exchange, INDICATORS, STATES};
use crate::modes::Contact;
use crate::outputs::SiOutputs;
use crate::params::{Excitation, Params};
use crate::stepper::{Nominal, si_outputs};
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
    pub fn new(params: &Params, t_start: f64) -> Result<Self, SlaveError> {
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
    pub fn read(r: &mut crate::codec::Reader, params: &Params, t_start: f64) -> crate::error::Result<Self> {
        let me = Exchange::read(r, params, t_start)?;
        let t = r.finite()?;
        let mut x = [0.0; STATES];
        for v in x.iter_mut() {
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

impl Slave {
    /// The running point, or before initialization (and in an Error state reached before it)
    /// the equilibrium the current values give, not kept: a getter changes nothing.
    fn run(&self) -> Result<std::borrow::Cow<'_, ExchangeRun>, String> {
        match &self.exchange {
            Some(r) => Ok(std::borrow::Cow::Borrowed(r)),
            None => ExchangeRun::new(&self.params, self.start_time)
                .map(std::borrow::Cow::Owned)
                .map_err(|e| e.to_string()),
        }
    }

    fn run_mut(&mut self) -> Result<&mut ExchangeRun, String> {
        self.exchange.as_mut().ok_or_else(|| NOT_INITIALIZED.to_string())
    }

    /// Builds the Model Exchange point from the current values (entering and leaving
    /// initialization: the equilibrium of the parameters set by then).
    pub(super) fn build_exchange(&mut self) -> Result<(), SlaveError> {
        if self.model_exchange {
            self.exchange = Some(ExchangeRun::new(&self.params, self.start_time)?);
        }
        Ok(())
    }

    /// New parameters (all or nothing). While running (inputs, tunables) the model takes
    /// them at the current point, keeping the mesh phase continuous. In initialization mode
    /// the point is rebuilt: it is the equilibrium of the values set so far, so that its
    /// states, and a state saved there, agree with the parameters.
    pub(super) fn exchange_params(&mut self, params: &Params, phase: Phase) -> Result<(), SlaveError> {
        if phase == Phase::Configuring {
            if self.exchange.is_some() {
                self.exchange = Some(ExchangeRun::new(params, self.start_time)?);
            }
            return Ok(());
        }
        if let Some(run) = &self.exchange {
            if run.me.model().excitation() == Excitation::ShaftAngle
                && params.worm_speed.to_bits() != self.params.worm_speed.to_bits()
            {
                return Err(crate::error::Error::InvalidArgument(
                    "in shaft-angle mode the worm's speed is a state: worm_speed is the prescribed-frequency mode's input"
                        .into(),
                )
                .into());
            }
            let mut next = run.clone();
            next.me.set_params(params, next.t)?;
            self.exchange = Some(next);
        }
        Ok(())
    }

    pub(super) fn exchange_outputs(&self) -> Option<SiOutputs> {
        self.exchange.as_ref().map(|r| r.outputs(&self.params))
    }

    pub(super) fn exchange_accelerations(&self) -> Option<[f64; 8]> {
        self.exchange.as_ref().map(|r| {
            let dx = r.derivatives();
            std::array::from_fn(|k| dx[8 + k])
        })
    }

    pub(super) fn exchange_indicators(&self) -> Option<[f64; INDICATORS]> {
        self.exchange.as_ref().map(|r| {
            let mut z = [0.0; INDICATORS];
            r.me.event_indicators(r.t, &r.x, &mut z);
            z
        })
    }

    pub(super) fn me_set_time(&mut self, t: f64) -> Result<(), String> {
        self.run_mut()?.t = t;
        Ok(())
    }

    pub(super) fn me_set_states(&mut self, x: &[f64]) -> Result<(), String> {
        self.run_mut()?.x.copy_from_slice(x);
        Ok(())
    }

    pub(super) fn me_states(&self, out: &mut [f64]) -> Result<(), String> {
        out.copy_from_slice(&self.run()?.x);
        Ok(())
    }

    pub(super) fn me_derivatives(&self, out: &mut [f64]) -> Result<(), String> {
        out.copy_from_slice(&self.run()?.derivatives());
        Ok(())
    }

    pub(super) fn me_indicators(&self, out: &mut [f64]) -> Result<(), String> {
        let run = self.run()?;
        let mut z = [0.0; INDICATORS];
        run.me.event_indicators(run.t, &run.x, &mut z);
        out.copy_from_slice(&z);
        Ok(())
    }

    pub(super) fn me_nominals(&self, out: &mut [f64]) -> Result<(), String> {
        out.copy_from_slice(&self.run()?.me.nominals());
        Ok(())
    }

    /// Why the importer's point cannot be continued from (see [`Exchange::out_of_range`]).
    pub(super) fn me_out_of_range(&self) -> Result<Option<String>, String> {
        let run = self.run()?;
        Ok(run.me.out_of_range(run.t, &run.x))
    }

    pub(super) fn me_update(&mut self) -> Result<EventUpdate, String> {
        Ok(self.run_mut()?.update())
    }
}
