//! The saved files, each with one type: every one round-trips (written, read back, written
//! again to the same bytes), and the files of the build before the typed readers
//! (tests/data/legacy, from commit 2047629) still read, or are refused with a message that
//! says why.

use std::path::{Path, PathBuf};
use wormgear::ode::Method;
use wormgear::params::Params;
use wormgear::settle::{LyapunovMode, Settling, Status};
use wormgear_study::bifurcation::{self, Branch, SweepPoint};
use wormgear_study::files::map_files;
use wormgear_study::files::resume::{ColumnLog, Lane, SweepResume};
use wormgear_study::files::run_record::{self, Job, OmegaSweepJob, RunRecord, RunStatus};
use wormgear_study::files::sweep_csv::{self, Abscissa};
use wormgear_study::regime::{MapColumn, MapSpec};
use wormgear_study::settings::{SweepOptions, SweepSettings};

fn legacy(dir: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/legacy")
        .join(dir)
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("wormgear-files-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn every_run_toml_of_the_build_before_reads_as_its_job() {
    let (p, info) = run_record::read(&legacy("sim/run.toml")).unwrap();
    assert_eq!(p, Params::default());
    assert_eq!(info.status, RunStatus::Complete);
    let Job::Simulate(j) = info.job else {
        panic!("{:?}", info.job)
    };
    assert_eq!((j.omega, j.periods, j.samples, j.method.as_str()), (1.2, 2, 4, "auto"));
    let (_, info) = run_record::read(&legacy("sweep/run.toml")).unwrap();
    let Job::OmegaSweep(j) = &info.job else {
        panic!("{:?}", info.job)
    };
    assert_eq!(j.omega.as_deref(), Some("0.8:1.2:5"));
    assert!(j.both_directions && j.chunks == 1 && !j.resumed);
    assert_eq!((j.settings.transient, j.settings.record), (20, 8));
    assert_eq!(j.settings.rtol, Some(1e-7));
    let (_, info) = run_record::read(&legacy("psweep/run.toml")).unwrap();
    assert!(matches!(&info.job, Job::ParameterSweep(j) if j.sweep == "backlash=5e-5:2e-4:4" && j.omega == 1.2));
    // Written as [0.08, 1]: the integer reads as the number it is.
    let (_, info) = run_record::read(&legacy("damping/run.toml")).unwrap();
    assert!(matches!(&info.job, Job::DampingStudy(j) if j.xi_p_values == [0.08, 1.0] && j.points == 4));
    let (_, info) = run_record::read(&legacy("map/run.toml")).unwrap();
    assert!(
        matches!(&info.job, Job::Map(j) if j.param == "mesh_damping_ratio=0.05,0.1" && j.executor.starts_with("local"))
    );
    let (_, info) = run_record::read(&legacy("isweep/run.toml")).unwrap();
    assert_eq!(info.status, RunStatus::Interrupted);
}

#[test]
fn a_run_record_round_trips_and_a_foreign_one_is_refused_with_its_reason() {
    let dir = tmp("record");
    let mut p = Params::default();
    p.set("load_torque", 0.1 + 0.2).unwrap();
    let job = Job::OmegaSweep(OmegaSweepJob {
        omega: None,
        worm_rpm: Some("500:2000:10".into()),
        mesh_hz: None,
        omega_range: format!("{:?}:{:?}:10", 1.0 / 3.0, 2.0),
        both_directions: true,
        chunks: 1,
        compare_seed: false,
        markers: Some("a,b.csv".into()),
        settings: SweepSettings {
            rtol: Some(1e-9),
            atol: Some(1e-11),
            method: Some(Method::Dop853),
            ..SweepSettings::default()
        },
        resumed: true,
    });
    let mut record = RunRecord::start(&dir, &p, job).unwrap();
    record.info.failed_points = vec!["omega 1 (up): a \"quoted\" reason".into()];
    record.write(RunStatus::Complete).unwrap();
    let (back_p, back) = run_record::read(&dir.join("run.toml")).unwrap();
    assert_eq!(back_p, p);
    assert_eq!(back.job, record.info.job);
    assert_eq!(back.failed_points, record.info.failed_points);
    assert_eq!(back.status, RunStatus::Complete);
    assert_eq!(
        run_record::text(&p, &back),
        std::fs::read_to_string(dir.join("run.toml")).unwrap()
    );
    // --params run.toml repeats the run's parameters.
    assert_eq!(
        wormgear_study::params_file::from_toml(&std::fs::read_to_string(dir.join("run.toml")).unwrap()).unwrap(),
        p
    );
    let text = std::fs::read_to_string(dir.join("run.toml")).unwrap();
    std::fs::write(
        dir.join("run.toml"),
        text.replace("run_command = \"bifurcation\"", "run_command = \"solve\""),
    )
    .unwrap();
    let e = run_record::read(&dir.join("run.toml")).unwrap_err().to_string();
    assert!(
        e.contains("not a run record this build reads") && e.contains("solve"),
        "{e}"
    );
}

#[test]
fn a_sweeps_resume_state_round_trips_to_the_bit_and_the_build_befores_reads() {
    let old = SweepResume::read(&legacy("isweep")).unwrap();
    let up = old.lane("up").unwrap();
    assert!(up.done >= 1 && up.next_state.is_some(), "{up:?}");
    assert!(old.lane("sideways").is_err());
    let dir = tmp("resume");
    let mut state = wormgear::State::zeros();
    state[3] = 0.1 + 0.2;
    state[15] = -1e-300;
    let r = SweepResume(
        [
            (
                "xi_1.2/up".to_string(),
                Lane {
                    done: 7,
                    next_state: Some(state),
                },
            ),
            (
                "xi_1.2/down".to_string(),
                Lane {
                    done: 0,
                    next_state: None,
                },
            ),
        ]
        .into(),
    );
    r.write(&dir).unwrap();
    assert_eq!(SweepResume::read(&dir).unwrap(), r);
    let text = std::fs::read_to_string(dir.join("resume.toml")).unwrap();
    std::fs::write(
        dir.join("resume.toml"),
        text.replacen("next_state = [\"", "next_state = [\"zz", 1),
    )
    .unwrap();
    assert!(SweepResume::read(&dir).unwrap_err().to_string().contains("hexadecimal"));
}

fn small_spec() -> MapSpec {
    let s = SweepSettings {
        settling: Settling::Fixed,
        transient: 20,
        record: 8,
        lyapunov: LyapunovMode::Never,
        ..SweepSettings::default()
    };
    MapSpec::new(
        Params::default(),
        "mesh_damping_ratio",
        vec![0.05, 0.1],
        bifurcation::omega_grid(0.9, 1.1, 3).unwrap(),
        s,
    )
    .unwrap()
}

#[test]
fn a_maps_column_log_keeps_whole_lines_and_the_build_befores_reads() {
    let (spec, run) = map_files::read_spec(&legacy("imap")).unwrap();
    assert!(!run.complete && run.columns == 24);
    for (index, bytes) in ColumnLog::read(&legacy("imap")).unwrap() {
        let c = MapColumn::from_bytes(&bytes).unwrap();
        assert_eq!((c.index, c.value.to_bits()), (index, spec.values[index].to_bits()));
    }
    let spec = small_spec();
    let dir = tmp("columns");
    let log = ColumnLog::open(&dir, false).unwrap();
    let c = wormgear_study::regime::column(&spec, 1).unwrap();
    assert!(log.push(1, &c.to_bytes()));
    drop(log);
    // A crash cuts the next line short: it is left out, and the next append starts afresh.
    let mut text = std::fs::read_to_string(dir.join("resume.toml")).unwrap();
    text.push_str("c0 = \"0a0b");
    std::fs::write(dir.join("resume.toml"), &text).unwrap();
    let read = ColumnLog::read(&dir).unwrap();
    assert_eq!(read.len(), 1);
    assert_eq!(MapColumn::from_bytes(&read[0].1).unwrap().to_bytes(), c.to_bytes());
    let log = ColumnLog::open(&dir, true).unwrap();
    let c0 = wormgear_study::regime::column(&spec, 0).unwrap();
    assert!(log.push(0, &c0.to_bytes()));
    drop(log);
    assert_eq!(ColumnLog::read(&dir).unwrap().len(), 2);
}

#[test]
fn a_map_toml_round_trips_and_a_later_format_is_refused() {
    let (spec, run) = map_files::read_spec(&legacy("map")).unwrap();
    assert!(run.complete && spec.values == [0.05, 0.1]);
    let dir = tmp("maptoml");
    map_files::write_spec(&dir, &spec, &run).unwrap();
    let (again, run2) = map_files::read_spec(&dir).unwrap();
    assert_eq!((again, run2), (spec.clone(), run));
    // Today's build writes the file of the build before to the byte.
    assert_eq!(
        std::fs::read_to_string(dir.join("map.toml")).unwrap(),
        std::fs::read_to_string(legacy("map/map.toml")).unwrap()
    );
    let text = spec.to_toml().replace("format = 1", "format = 2");
    let e = MapSpec::from_toml(&text).unwrap_err().to_string();
    assert!(e.contains("format Some(2)") && e.contains("mixed versions"), "{e}");
}

#[test]
fn the_sweep_csvs_read_back_by_column_name_to_the_same_bytes() {
    for (dir, x) in [
        ("sweep", Abscissa::Omega),
        ("isweep", Abscissa::Omega),
        (
            "psweep",
            Abscissa::Parameter {
                name: "backlash",
                omega: 1.2,
            },
        ),
    ] {
        let (p, info) = run_record::read(&legacy(&format!("{dir}/run.toml"))).unwrap();
        let pts = sweep_csv::read(&legacy(dir), x, &info.failed_points).unwrap();
        assert!(!pts.is_empty());
        assert!(
            pts.iter()
                .all(|q| q.result.impacts_by_side.is_none() && q.result.end_state[0].is_nan())
        );
        let (points, summary) = sweep_csv::write(&p, &pts, x);
        assert_eq!(
            summary,
            std::fs::read_to_string(legacy(dir).join("summary.csv")).unwrap(),
            "{dir}"
        );
        assert_eq!(
            points,
            std::fs::read_to_string(legacy(dir).join("points.csv")).unwrap(),
            "{dir}"
        );
    }
    // By name: the columns in another order read the same.
    let dir = tmp("csv-order");
    let rewrite = |name: &str| {
        let mut rd = csv::Reader::from_path(legacy("sweep").join(name)).unwrap();
        let h = rd.headers().unwrap().clone();
        let order: Vec<usize> = (0..h.len()).rev().collect();
        let mut w = csv::Writer::from_path(dir.join(name)).unwrap();
        w.write_record(order.iter().map(|&k| &h[k])).unwrap();
        for r in rd.records() {
            let r = r.unwrap();
            w.write_record(order.iter().map(|&k| &r[k])).unwrap();
        }
    };
    rewrite("summary.csv");
    rewrite("points.csv");
    let a = sweep_csv::read(&legacy("sweep"), Abscissa::Omega, &[]).unwrap();
    let b = sweep_csv::read(&dir, Abscissa::Omega, &[]).unwrap();
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
    // A missing column is named.
    std::fs::write(dir.join("summary.csv"), "omega,branch\n1,up\n").unwrap();
    let e = sweep_csv::read(&dir, Abscissa::Omega, &[]).unwrap_err().to_string();
    assert!(e.contains("no `start` column"), "{e}");
}

#[test]
fn a_failed_point_reads_back_with_its_kind_and_the_message_of_run_toml() {
    let literal = Params {
        formulation: wormgear::Formulation::SeedLiteral,
        ..Params::default()
    };
    let opts = SweepSettings {
        settling: Settling::Fixed,
        transient: 5,
        record: 4,
        ..SweepSettings::default()
    }
    .options()
    .unwrap();
    let pts: Vec<SweepPoint> = bifurcation::sweep(
        &literal,
        &[1.0, 1.2],
        &[Branch::Up],
        &SweepOptions { chunks: 1, ..opts },
        &|_| {},
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap();
    assert!(pts.iter().all(|q| q.result.status.failed()));
    let dir = tmp("failed");
    let (points, summary) = sweep_csv::write(&literal, &pts, Abscissa::Omega);
    std::fs::write(dir.join("points.csv"), points).unwrap();
    std::fs::write(dir.join("summary.csv"), summary).unwrap();
    let lines = sweep_csv::failure_lines(&pts, Abscissa::Omega);
    let back = sweep_csv::read(&dir, Abscissa::Omega, &lines).unwrap();
    for (a, b) in pts.iter().zip(&back) {
        assert_eq!(a.result.status, b.result.status);
        let Status::Failed(f) = &b.result.status else {
            unreachable!()
        };
        assert_eq!(f.kind, wormgear::error::ErrorKind::Diverged);
        assert!(f.message.contains("diverged"), "{}", f.message);
    }
}
