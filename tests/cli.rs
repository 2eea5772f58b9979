//! The `wormgear` binary: errors and the documented output files.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn wormgear(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wormgear"))
        .args(args)
        .output()
        .expect("runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("wormgear-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn csv(path: &Path) -> (String, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    (
        header,
        lines.map(|l| l.split(',').map(str::to_string).collect()).collect(),
    )
}

#[test]
fn unknown_parameters_and_bad_values_are_clear_errors() {
    let o = wormgear(&["params", "--set", "worm_mas=1.2"]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("unknown parameter `worm_mas`") && e.contains("worm_mass") && e.contains("backlash"),
        "{e}"
    );
    let o = wormgear(&["params", "--set", "worm_mass=-1"]);
    assert!(!o.status.success() && stderr(&o).contains("worm_mass") && stderr(&o).contains("> 0"));
    let o = wormgear(&["params", "--set", "worm_mass=heavy"]);
    assert!(!o.status.success() && stderr(&o).contains("not a number"));
    let o = wormgear(&["params", "--set", "worm_mass"]);
    assert!(!o.status.success() && stderr(&o).contains("name=value"));
    let dir = tmp("toml");
    let file = dir.join("p.toml");
    std::fs::write(&file, "mesh_damping_ratio = 1.2\nwheel_teth = 37\n").unwrap();
    let o = wormgear(&["params", "--params", file.to_str().unwrap()]);
    assert!(!o.status.success() && stderr(&o).contains("wheel_teth") && stderr(&o).contains("wheel_teeth"));
    std::fs::write(&file, "mesh_damping_ratio = 1.2\nformulation = \"seed-literal\"\n").unwrap();
    let o = wormgear(&["params", "--params", file.to_str().unwrap(), "--set", "backlash=2e-4"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    let row = |name: &str| {
        out.lines()
            .find(|l| l.starts_with(&format!("{name} ")))
            .unwrap()
            .to_string()
    };
    assert!(
        row("mesh_damping_ratio").split_whitespace().nth(3) == Some("1.2"),
        "{}",
        row("mesh_damping_ratio")
    );
    assert!(row("backlash").split_whitespace().nth(3) == Some("0.0002"));
    assert!(row("formulation").contains("seed-literal"));
}

#[test]
fn params_lists_every_parameter_with_unit_and_default() {
    let o = wormgear(&["params"]);
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    for p in wormgear::PARAMETERS {
        let line = out
            .lines()
            .find(|l| l.starts_with(&format!("{} ", p.name)))
            .expect(p.name);
        assert!(line.contains(p.unit) && line.contains(&p.default.to_string()), "{line}");
    }
}

#[test]
fn bad_ranges_are_rejected() {
    for r in ["2.5:0.1:10", "0.1:2.5", "0:1:10", "0.1:2.5:1", "a:b:c", "0.1:2.5:-3"] {
        let o = wormgear(&["bifurcation", "--omega", r]);
        assert!(!o.status.success(), "{r}");
        assert!(stderr(&o).contains("MIN:MAX:POINTS"), "{r}: {}", stderr(&o));
    }
    let o = wormgear(&["simulate", "--omega", "-1"]);
    assert!(!o.status.success() && stderr(&o).contains("--omega"));
}

#[test]
fn a_small_sweep_writes_the_documented_files() {
    let dir = tmp("sweep");
    let o = wormgear(&[
        "bifurcation",
        "--omega",
        "0.5:1.4:4",
        "--transient",
        "30",
        "--record",
        "8",
        "--both-directions",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    for f in ["points.csv", "summary.csv", "bifurcation.png", "bifurcations.txt"] {
        assert!(
            stdout.contains(&format!("wrote {}", dir.join(f).display())),
            "{f} not reported:\n{stdout}"
        );
        assert!(std::fs::metadata(dir.join(f)).unwrap().len() > 0);
    }
    assert!(stdout.contains("Seed's values") && stdout.contains("0.5089"));
    let (h, rows) = csv(&dir.join("points.csv"));
    assert_eq!(h, "omega,branch,xn,xn_dot");
    assert_eq!(rows.len(), 4 * 2 * 8);
    assert!(rows.iter().all(|r| r[1] == "up" || r[1] == "down"));
    let (h, rows) = csv(&dir.join("summary.csv"));
    assert_eq!(h, "omega,branch,period,impacts_per_period,xn_min,xn_max,lyapunov");
    assert_eq!(rows.len(), 8);
    for r in &rows {
        let period: u32 = r[2].parse().unwrap();
        assert!(period <= 16);
        let (lo, hi): (f64, f64) = (r[4].parse().unwrap(), r[5].parse().unwrap());
        assert!(lo <= hi);
        assert!(r[6].parse::<f64>().unwrap().is_finite());
    }
    assert_eq!(&std::fs::read(dir.join("bifurcation.png")).unwrap()[1..4], b"PNG");
}

#[test]
fn simulate_writes_time_series_events_and_plots() {
    let dir = tmp("sim");
    let o = wormgear(&[
        "simulate",
        "--omega",
        "1.2",
        "--periods",
        "5",
        "--transient",
        "50",
        "--samples",
        "16",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (h, rows) = csv(&dir.join("timeseries.csv"));
    let cols: Vec<&str> = h.split(',').collect();
    assert_eq!(cols.len(), 1 + 16 + 4);
    assert_eq!(cols[0], "tau");
    assert_eq!(&cols[17..], &["xn", "xn_dot", "P", "contact"]);
    assert_eq!(rows.len(), 5 * 16 + 1);
    assert!(rows.iter().all(|r| ["-1", "0", "1"].contains(&r[20].as_str())));
    let (h, rows) = csv(&dir.join("events.csv"));
    assert_eq!(h, "tau,surface,direction,kind");
    assert!(
        rows.iter()
            .any(|r| r[3] == "impact-drive" && r[1] == "mesh+b" && r[2] == "rising")
    );
    for f in ["phase.png", "poincare.png", "time.png"] {
        assert_eq!(&std::fs::read(dir.join(f)).unwrap()[1..4], b"PNG", "{f}");
    }
}

#[test]
fn the_damping_study_writes_three_diagrams_and_a_summary() {
    let dir = tmp("damping");
    let o = wormgear(&[
        "damping-study",
        "--points",
        "3",
        "--transient",
        "20",
        "--record",
        "6",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (h, rows) = csv(&dir.join("damping_summary.csv"));
    assert_eq!(h, "xi_p,chaotic_points,chaotic_intervals,grazing_omega");
    assert_eq!(
        rows.iter().map(|r| r[0].as_str()).collect::<Vec<_>>(),
        vec!["0.08", "1", "1.2"]
    );
    for xi in ["0.08", "1", "1.2"] {
        assert!(dir.join(format!("xi_{xi}")).join("summary.csv").exists());
    }
    assert!(String::from_utf8_lossy(&o.stdout).contains("xi_p = 1.2:"));
    assert_eq!(&std::fs::read(dir.join("damping_study.png")).unwrap()[1..4], b"PNG");
}
