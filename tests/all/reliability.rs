//! Regression tests of the `vdcgen` program's reliability, each reproducing a failure first
//! seen as an attacker or a careless integrator would cause it: special files as inputs, full
//! disks, concurrent writers, outputs that are inputs, durations and steps the machine cannot
//! do, degenerate motion times, and the messages of those cases.
#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_vdcgen")
}

fn model() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("model.yaml")
}

/// A fresh directory for one test.
fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("reliability-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs vdcgen in `cwd` with a wall-clock limit (a hang is a failure, not a stuck test) and a
/// 2 GB address-space limit (an unbounded allocation is a failure, not an OOM-killed machine).
fn run_in(cwd: &Path, args: &[&str], limit: Duration) -> Output {
    let mut cmd = Command::new("sh");
    cmd.arg("-c").arg("ulimit -v 2000000; exec \"$@\"").arg("sh").arg(bin()).args(args).current_dir(cwd);
    timed(cmd, limit)
}

fn timed(mut cmd: Command, limit: Duration) -> Output {
    let mut child = cmd.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            child.kill().unwrap();
            panic!("{cmd:?} ran past {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const LIMIT: Duration = Duration::from_secs(60);

#[test]
fn special_files_are_refused_after_a_bounded_read() {
    let d = dir("special");
    let m = model();
    let m = m.to_str().unwrap();
    // /dev/zero reports size 0 and never ends: `check` grew to gigabytes, `trajectory` was
    // OOM-killed. Now both stop one byte past their limit (under the 2 GB limit of `run_in`).
    let o = run_in(&d, &["check", "/dev/zero"], LIMIT);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("larger than 1 MiB"), "{}", stderr(&o));
    let o = run_in(&d, &["trajectory", "--model", m, "--input", "/dev/zero", "-o", "f.csv"], LIMIT);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("/dev/zero: line 1 is longer than 16 MiB"), "{}", stderr(&o));
    // A FIFO fed without end (by `yes`): the same.
    let fifo = d.join("model.fifo");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let mut feeder =
        Command::new("sh").arg("-c").arg(format!("yes '# a comment' > {}", fifo.display())).spawn().unwrap();
    let o = run_in(&d, &["check", fifo.to_str().unwrap()], LIMIT);
    let _ = feeder.kill();
    let _ = feeder.wait();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("larger than 1 MiB"), "{}", stderr(&o));
    // The negative control: the model itself is read.
    assert!(run_in(&d, &["check", m], LIMIT).status.success());
}

#[test]
fn a_full_standard_output_is_an_error() {
    let m = model();
    let m = m.to_str().unwrap();
    let home = "0.7853981633974483,-1.5707963267948966,0.5";
    let cases: [&[&str]; 4] = [
        &["generate", m],
        &["eval", "--model", m, "--theta", home],
        &["check", m],
        &["simulate", "--model", m, "--motion", "joint", "--duration", "0.05", "--json"],
    ];
    for args in cases {
        let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
        let mut cmd = Command::new(bin());
        cmd.args(args).stdout(full).stderr(Stdio::piped());
        let o = cmd.output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?} exit 0 on a full disk: {}", stderr(&o));
        assert!(stderr(&o).contains("cannot write to standard output"), "{args:?}: {}", stderr(&o));
        // The negative control: to a pipe, success.
        let o = Command::new(bin()).args(args).output().unwrap();
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    }
}

/// Runs `args` under `ulimit -f` (KiB): a write past the limit fails with EFBIG, as on a full
/// disk (SIGXFSZ ignored, so the write returns the error instead of killing the process).
fn run_with_file_limit(cwd: &Path, kib: u32, args: &[&str]) -> Output {
    let mut cmd = Command::new("sh");
    cmd.arg("-c")
        .arg(format!("trap '' XFSZ; ulimit -f {kib}; exec \"$@\""))
        .arg("sh")
        .arg(bin())
        .args(args)
        .current_dir(cwd);
    timed(cmd, LIMIT)
}

#[test]
fn a_failed_write_keeps_the_old_file_whole() {
    let d = dir("full");
    let m = model();
    let m = m.to_str().unwrap();
    let old = "time_s,old\n0,1\n";
    for (name, args) in [
        ("forces.csv", vec!["trajectory", "--model", m, "--duration", "2", "-o", "forces.csv"]),
        (
            "sim.csv",
            vec!["simulate", "--model", m, "--motion", "joint", "--duration", "0.5", "-o", "sim.csv"],
        ),
        ("code.rs", vec!["generate", m, "-o", "code.rs"]),
    ] {
        std::fs::write(d.join(name), old).unwrap();
        // 64 KiB: every output here is larger.
        let o = run_with_file_limit(&d, 64, &args);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        assert!(stderr(&o).contains(&format!("cannot write {name}")), "{name}: {}", stderr(&o));
        assert_eq!(std::fs::read_to_string(d.join(name)).unwrap(), old, "{name}: the old file is kept whole");
        let left: Vec<_> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(left.len(), 1, "{name}: no temporary is left behind: {left:?}");
        // The negative control: without the limit the file is replaced.
        let o = run_in(&d, &args, LIMIT);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        assert_ne!(std::fs::read_to_string(d.join(name)).unwrap(), old);
        std::fs::remove_file(d.join(name)).unwrap();
    }
}

#[test]
fn two_writers_of_one_path_do_not_interleave() {
    let d = dir("concurrent");
    let m = model();
    let m = m.to_str().unwrap();
    let spawn = |duration: &str| {
        Command::new(bin())
            .args(["simulate", "--model", m, "--motion", "joint", "--duration", duration, "-o", "same.csv"])
            .current_dir(&d)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    for _ in 0..3 {
        let (a, b) = (spawn("1.0"), spawn("1.5"));
        let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
        assert!(a.status.success() && b.status.success(), "{} {}", stderr(&a), stderr(&b));
        // The file is one whole run: its header, then 1000 or 1500 rows of the header's width.
        let text = std::fs::read_to_string(d.join("same.csv")).unwrap();
        let mut lines = text.lines();
        let width = lines.next().unwrap().split(',').count();
        let rows: Vec<&str> = lines.collect();
        assert!(rows.len() == 1000 || rows.len() == 1500, "{} rows", rows.len());
        assert!(rows.iter().all(|r| r.split(',').count() == width), "a row of another width");
        let times: Vec<f64> = rows.iter().map(|r| r.split(',').next().unwrap().parse().unwrap()).collect();
        assert!(times.windows(2).all(|w| w[1] > w[0]), "times out of order: rows interleaved");
    }
}

#[test]
fn an_output_that_is_an_input_is_refused() {
    let d = dir("same");
    std::fs::copy(model(), d.join("m.yaml")).unwrap();
    let text = std::fs::read_to_string(d.join("m.yaml")).unwrap();
    let o = run_in(&d, &["generate", "m.yaml", "-o", "m.yaml"], LIMIT);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("the output m.yaml is the input m.yaml"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(d.join("m.yaml")).unwrap(), text, "the model is untouched");
    // Through another spelling of the path, and for the other writers.
    let o = run_in(&d, &["generate", "--model", "m.yaml", "-o", "./m.yaml"], LIMIT);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let csv = "t,theta1,theta2,x3\n0,0.78,-1.57,0.5\n0.001,0.78,-1.57,0.5\n0.002,0.78,-1.57,0.5\n";
    std::fs::write(d.join("motion.csv"), csv).unwrap();
    let o =
        run_in(&d, &["trajectory", "--model", "m.yaml", "--input", "motion.csv", "-o", "motion.csv"], LIMIT);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(d.join("motion.csv")).unwrap(), csv);
    let o = run_in(
        &d,
        &["simulate", "--model", "m.yaml", "--motion", "joint", "--duration", "0.1", "-o", "m.yaml"],
        LIMIT,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let o = run_in(&d, &["draw", "--model", "m.yaml", "-o", "m.yaml"], LIMIT);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(d.join("m.yaml")).unwrap(), text);
    // The negative control: another output path is written.
    assert!(run_in(&d, &["generate", "m.yaml", "-o", "m.rs"], LIMIT).status.success());
}

#[test]
fn durations_and_steps_beyond_the_machine_are_refused_at_once() {
    let d = dir("durations");
    let m = model();
    let m = m.to_str().unwrap();
    let quick = Duration::from_secs(20);
    for args in [
        // An 8 TB allocation that aborted with a backtrace (rc 134).
        vec!["trajectory", "--model", m, "--duration", "1e9"],
        // 3.4 GB in memory, 4.9 GB written.
        vec!["trajectory", "--model", m, "--duration", "1e4"],
        vec!["trajectory", "--model", m, "--cartesian", "--duration", "1e9"],
        // Ran on for ever at 170 MB/s.
        vec!["simulate", "--model", m, "--duration", "1e9", "-o", "sim.csv"],
        // 10¹² plant steps.
        vec!["simulate", "--model", m, "--plant-step", "1e-12", "--duration", "1"],
        // A plant step that does not divide the sample time is a usage error (2), not a run
        // that stopped (1).
        vec!["simulate", "--model", m, "--plant-step", "3e-4", "--duration", "0.1"],
    ] {
        let o = run_in(&d, &args, quick);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).starts_with("error: "), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    }
    assert!(!d.join("sim.csv").exists(), "nothing written before the check");
    // The negative control: a duration the machine can do runs.
    let o = run_in(&d, &["trajectory", "--model", m, "--duration", "1", "-o", "f.csv"], LIMIT);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn degenerate_motion_times_are_located_errors() {
    let d = dir("times");
    let m = model();
    let m = m.to_str().unwrap();
    let write = |name: &str, rows: &[(f64, f64)]| {
        let mut s = String::from("t,theta1,theta2,x3\n");
        for (t, q) in rows {
            s.push_str(&format!("{t:e},{q},-1.5707963267948966,0.5\n"));
        }
        std::fs::write(d.join(name), s).unwrap();
    };
    // Times i·1e-300 with a jumping θ1: exit 0 with θ̇ = θ̈ = 0 everywhere (the fit's squares
    // underflowed); now the step is refused at its line.
    let jumping: Vec<(f64, f64)> =
        (0..20).map(|i| (i as f64 * 1e-300, 0.78 + 0.1 * (i % 2) as f64)).collect();
    write("tiny.csv", &jumping);
    // dt = 1e-12: an acceleration of 6e7 m/s² passed with a warning.
    let fast: Vec<(f64, f64)> = (0..20).map(|i| (i as f64 * 1e-12, 0.78 + 1e-6 * (i % 2) as f64)).collect();
    write("fast.csv", &fast);
    // 0, 1e300, 2e300: hung.
    write("huge.csv", &[(0.0, 0.78), (1e300, 0.78), (2e300, 0.78)]);
    // A jump of 0.5 rad between two samples at 10 kHz: an acceleration no manipulator reaches.
    let jump: Vec<(f64, f64)> =
        (0..50).map(|i| (i as f64 * 1e-4, if i < 25 { 0.78 } else { 1.28 })).collect();
    write("jump.csv", &jump);
    for (file, line, words) in [
        ("tiny.csv", 3, "time step 1e-300 s"),
        ("fast.csv", 3, "time step 1e-12 s"),
        ("huge.csv", 3, "time 1e300 s is beyond"),
        ("jump.csv", 0, "beyond the 1e5 rad/s²"),
    ] {
        for cmd in ["trajectory", "simulate"] {
            let args: Vec<&str> = match cmd {
                "trajectory" => vec!["trajectory", "--model", m, "--input", file, "-o", "out.csv"],
                _ => vec!["simulate", "--model", m, "--motion", file],
            };
            let o = run_in(&d, &args, Duration::from_secs(20));
            let e = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{cmd} {file}: {e}");
            assert!(e.contains(words), "{cmd} {file}: {e}");
            if line > 0 {
                assert!(e.contains(&format!("{file}:{line}: ")), "{cmd} {file}: {e}");
            }
            assert!(e.len() < 1000, "a short message: {e}");
        }
    }
    // The negative control: the same motion at a millisecond step, gently, reads.
    let gentle: Vec<(f64, f64)> = (0..50).map(|i| (i as f64 * 1e-3, 0.78 + 1e-4 * i as f64)).collect();
    write("gentle.csv", &gentle);
    let o = run_in(&d, &["trajectory", "--model", m, "--input", "gentle.csv", "-o", "out.csv"], LIMIT);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn messages_stay_short_and_name_the_input() {
    let d = dir("messages");
    let m = model();
    let m = m.to_str().unwrap();
    // 200 000 unknown columns gave 50 MB of errors.
    let header: Vec<String> = std::iter::once("t,theta1,theta2,x3".to_string())
        .chain((0..200_000).map(|i| format!("junk{i}")))
        .collect();
    std::fs::write(d.join("wide.csv"), header.join(",") + "\n").unwrap();
    let o = run_in(&d, &["trajectory", "--model", m, "--input", "wide.csv"], LIMIT);
    assert_eq!(o.status.code(), Some(2));
    assert!(o.stderr.len() < 20_000, "{} bytes of errors", o.stderr.len());
    assert!(stderr(&o).contains("and 199980 more problems"), "{}", stderr(&o));
    // A 200 kB expression was echoed whole in its error: now the part around the error.
    let text = std::fs::read_to_string(model()).unwrap();
    let mass = text.lines().find(|l| l.trim_start().starts_with("mass: ")).unwrap().trim().to_string();
    let long = format!("mass: 1{}", " + 1".repeat(50_000));
    std::fs::write(d.join("long.yaml"), text.replacen(&mass, &long, 1)).unwrap();
    let o = run_in(&d, &["check", "long.yaml"], LIMIT);
    assert_eq!(o.status.code(), Some(2));
    assert!(o.stderr.len() < 2_000, "{} bytes: {}", o.stderr.len(), stderr(&o));
    assert!(stderr(&o).contains("(an expression of 200001 characters)"), "{}", stderr(&o));
    // Spaces after the commas of a list are accepted.
    let o = run_in(&d, &["eval", "--model", m, "--theta", "0.785, -1.571, 0.5"], LIMIT);
    assert!(o.status.success(), "{}", stderr(&o));
    // Rates of 1e300: the message names the input, not an internal signal.
    let o = run_in(
        &d,
        &["control", "--model", m, "--theta", "0.785,-1.571,0.5", "--desired-theta-dot", "1e300,0,0"],
        LIMIT,
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("--desired-theta-dot[0] = 1e300 is too large"), "{}", stderr(&o));
    // `trajectory --input f.csv -o g.csv` writes g.csv only (it also wrote g.png unasked).
    let csv: String = std::iter::once("t,theta1,theta2,x3".to_string())
        .chain((0..20).map(|i| format!("{},0.78,-1.57,0.5", i as f64 * 1e-3)))
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(d.join("f.csv"), csv).unwrap();
    let o = run_in(&d, &["trajectory", "--model", m, "--input", "f.csv", "-o", "g.csv"], LIMIT);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.join("g.csv").exists() && !d.join("g.png").exists());
    let o = run_in(
        &d,
        &["trajectory", "--model", m, "--input", "f.csv", "-o", "g.csv", "--plot", "g.png"],
        LIMIT,
    );
    assert!(o.status.success() && d.join("g.png").exists(), "{}", stderr(&o));
    // The Cartesian simulation's summary prints no NaN.
    let o = run_in(&d, &["simulate", "--model", m, "--duration", "0.2"], LIMIT);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!String::from_utf8_lossy(&o.stdout).contains("NaN"), "{}", String::from_utf8_lossy(&o.stdout));
}
