//! Regime maps: the mesh frequency ω against one more parameter (load torque, damping,
//! backlash, support stiffness, ...). Each column of the map is one value of the parameter
//! and a two-way continuation along ω (up and down, as `bifurcation::sweep` runs them), so
//! that coexisting attractors and hysteresis show.
//!
//! A column is the unit of work: it runs in one call ([`column`](fn@column)), its result travels as
//! bytes ([`MapColumn::to_bytes`], exact to the bit, NaN included) and the map is assembled
//! from columns in any order ([`RegimeMap::from_columns`]). On one machine [`map_until`] runs
//! the columns on rayon; a Dask cluster runs them as tasks (the Python package). Every column
//! depends only on its own inputs, so the map is the same bytes whatever ran it.
//!
//! - [`spec`]: the map's spec, as the text its tasks carry;
//! - [`column`](mod@column): one column, its cells and their regimes, as bytes;
//! - [`map`]: the columns run and assembled. Its files (map.csv, map.toml, the figure) are
//!   `files/map_files.rs`'s.

pub mod column;
pub mod map;
pub mod spec;

pub use column::{MapCell, MapColumn, Regime, column, column_until};
pub use map::{RegimeMap, map_columns_until, map_until};
pub use spec::{MAX_MAP_POINTS, MapSpec};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bifurcation;
    use crate::settings::SweepSettings;
    use wormgear::error::Error;
    use wormgear::ode::Method;
    use wormgear::params::Params;
    use wormgear::settle::{LyapunovMode, Settling};

    fn spec() -> MapSpec {
        let o = SweepSettings {
            settling: Settling::Fixed,
            transient: 20,
            record: 8,
            ..SweepSettings::default()
        };
        MapSpec::new(
            Params::default(),
            "mesh_damping_ratio",
            vec![0.05, 0.1],
            bifurcation::omega_grid(0.8, 1.2, 3).unwrap(),
            o,
        )
        .unwrap()
    }

    #[test]
    fn a_column_travels_as_bytes_bit_for_bit() {
        let s = spec();
        let c = column(&s, 1).unwrap();
        assert_eq!(c.cells.len(), 6);
        let back = MapColumn::from_bytes(&c.to_bytes()).unwrap();
        // NaN fields compare by bits through the bytes again.
        assert_eq!(back.to_bytes(), c.to_bytes());
        assert_eq!(back.value, 0.1);
        let failed = MapColumn::failed(&s, 0, "worker lost");
        assert_eq!(
            MapColumn::from_bytes(&failed.to_bytes()).unwrap().to_bytes(),
            failed.to_bytes()
        );
        let mut bytes = c.to_bytes();
        bytes.push(0);
        assert!(MapColumn::from_bytes(&bytes).is_err());
        assert!(MapColumn::from_bytes(&bytes[..bytes.len() - 9]).is_err());
    }

    #[test]
    fn a_spec_round_trips_through_toml_to_the_bit() {
        let mut p = Params::default();
        p.set("load_torque", 0.1 + 0.2).unwrap();
        let s = MapSpec::new(
            p,
            "mesh_damping_ratio",
            vec![0.05, 1.0 / 3.0],
            bifurcation::omega_grid(0.8, 1.2, 7).unwrap(),
            SweepSettings {
                rtol: Some(1e-8),
                lyapunov: LyapunovMode::Always,
                method: Some(Method::Dop853),
                ..SweepSettings::default()
            },
        )
        .unwrap();
        let back = MapSpec::from_toml(&s.to_toml()).unwrap();
        assert_eq!(back, s);
        assert_eq!(back.values[1].to_bits(), (1.0f64 / 3.0).to_bits());
        assert!(MapSpec::from_toml(&s.to_toml().replace("format = 1", "format = 2")).is_err());
    }

    #[test]
    fn a_torque_map_keeps_the_pair_balanced() {
        let s = spec();
        let t = MapSpec::new(
            s.params.clone(),
            "load_torque",
            vec![500.0, 1000.0],
            s.omegas.clone(),
            s.settings.clone(),
        )
        .unwrap();
        for (j, v) in [500.0, 1000.0].into_iter().enumerate() {
            let p = t.column_params(j).unwrap();
            assert_eq!(p.load_torque, v);
            approx::assert_relative_eq!(p.balanced_load_torque().unwrap(), v, max_relative = 1e-15);
        }
        let u = MapSpec::new(
            s.params.clone(),
            "input_torque",
            vec![10.0],
            s.omegas.clone(),
            s.settings.clone(),
        )
        .unwrap();
        let p = u.column_params(0).unwrap();
        assert_eq!(p.load_torque, 10.0 * p.wheel_teeth / p.worm_threads);
        // The speed is the other axis.
        assert!(
            MapSpec::new(
                s.params.clone(),
                "worm_speed",
                vec![1.0],
                s.omegas.clone(),
                s.settings.clone()
            )
            .is_err()
        );
    }

    #[test]
    fn bad_specs_are_refused_before_any_work() {
        let s = spec();
        let bad = |name: &str, values: Vec<f64>| {
            MapSpec::new(s.params.clone(), name, values, s.omegas.clone(), s.settings.clone()).unwrap_err()
        };
        assert!(matches!(bad("no_such", vec![1.0]), Error::UnknownParameter { .. }));
        assert!(matches!(
            bad("mesh_damping_ratio", vec![-1.0]),
            Error::InvalidParameter {
                field: "mesh_damping_ratio",
                ..
            }
        ));
        assert!(matches!(
            bad("mesh_damping_ratio", vec![0.2, 0.1]),
            Error::InvalidArgument(_)
        ));
        assert!(matches!(bad("mesh_damping_ratio", vec![]), Error::InvalidArgument(_)));
    }

    #[test]
    fn columns_assemble_in_any_order_and_foreign_ones_are_refused() {
        let s = spec();
        let a = column(&s, 0).unwrap();
        let b = column(&s, 1).unwrap();
        let m1 = RegimeMap::from_columns(&s, vec![a.clone(), b.clone()]).unwrap();
        let m2 = RegimeMap::from_columns(&s, vec![b.clone(), a.clone()]).unwrap();
        assert_eq!(m1.csv(&s.params), m2.csv(&s.params));
        assert!(m1.is_complete(&s));
        let mut wrong = b.clone();
        wrong.index = 0;
        assert!(RegimeMap::from_columns(&s, vec![wrong]).is_err());
        assert!(RegimeMap::from_columns(&s, vec![a.clone(), a]).is_err());
        // 2 columns x 3 omegas x 2 branches, plus the header.
        assert_eq!(m1.csv(&s.params).lines().count(), 13);
    }
}
