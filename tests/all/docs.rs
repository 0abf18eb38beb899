//! The README and the user guide (`docs/`) against the program and the code they describe:
//!
//! - every `vdcgen` command line of their `sh` blocks runs and exits 0; every other command line
//!   is one `.ci/run` runs, or is listed in [`NOT_RUN_HERE`] with the reason and where it is
//!   checked;
//! - the README's figures at home are what `vdcgen eval --json` prints;
//! - the model-file page's error example is what `vdcgen check` prints for that file;
//! - the guide's excerpt of the generated code is the committed snapshot's text;
//! - every relative link and `#anchor` resolves; the README stays short; no page cites the
//!   project's tracker (a user cannot look an issue up).
//!
//! The Rust blocks are compiled and run by `cargo test --doc` (`src/lib.rs`), the C blocks by
//! `ffi/tests/docs_c.rs`, the Python blocks by `python/tests/test_docs.py`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The README and the guide's own pages; `docs/iha-manipulator.md` and `docs/vdc-control.md` are
/// reference notes copied unchanged into the repository (their code blocks are excerpts of the
/// published model, not instructions), so only their links are checked.
fn documents() -> Vec<PathBuf> {
    let mut docs = vec![Path::new(ROOT).join("README.md")];
    let mut pages: Vec<PathBuf> = std::fs::read_dir(Path::new(ROOT).join("docs"))
        .expect("docs/")
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    pages.sort();
    docs.extend(pages);
    docs
}

fn is_reference_note(path: &Path) -> bool {
    path.ends_with("docs/iha-manipulator.md") || path.ends_with("docs/vdc-control.md")
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The fenced blocks of `text` whose info string is `lang`, with the line each starts on.
fn blocks(text: &str, lang: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut open: Option<(usize, bool, String)> = None;
    for (i, line) in text.lines().enumerate() {
        match (line.trim_start().strip_prefix("```"), open.as_mut()) {
            (Some(info), None) => open = Some((i + 2, info.trim() == lang, String::new())),
            (Some(_), Some(_)) => {
                let (start, wanted, body) = open.take().expect("an open block");
                if wanted {
                    out.push((start, body));
                }
            }
            (None, Some((_, _, body))) => {
                body.push_str(line);
                body.push('\n');
            }
            (None, None) => {}
        }
    }
    out
}

/// The command lines of an `sh` block: continuation lines joined, comments and blank lines
/// dropped.
fn command_lines(block: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut pending = String::new();
    for line in block.lines() {
        let line = match line.find(" #") {
            Some(i) => &line[..i],
            None if line.trim_start().starts_with('#') => "",
            None => line,
        };
        match line.trim_end().strip_suffix('\\') {
            Some(part) => pending.push_str(part.trim_start()),
            None => {
                pending.push_str(line.trim());
                if !pending.is_empty() {
                    out.push(std::mem::take(&mut pending));
                }
            }
        }
    }
    out
}

/// Shell words (the documented lines use no quoting).
fn words(line: &str) -> Vec<&str> {
    line.split_whitespace().collect()
}

/// Command lines not run by this test, by prefix, with the reason and where they are checked.
const NOT_RUN_HERE: &[(&str, &str)] = &[
    ("cargo test", "the test suite itself (.ci/run runs `cargo test --workspace`)"),
    ("cargo run --release --example scale", "builds and times ten crates (105 s); docs/scale.md is one run"),
    (
        "cargo build -p vdcgen-ffi --release",
        "ffi/tests/docs_c.rs and c_example.rs link the library cargo test builds",
    ),
    ("cc -std=c99", "ffi/tests/docs_c.rs compiles the documented C the same way (`my.c` is the user's file)"),
    ("python3 -m venv", ".ci/run installs ./python into a venv and runs python/tests"),
    ("VDCGEN_BLESS=1", "rewrites a committed file; the test it names checks that file"),
    ("VDCGEN_PROPERTY_CASES=", "the test suite with the full sweep (.ci/run sets it)"),
    ("rustup target add", "needs the network; .ci/run does it when it can"),
    (
        "cargo build -p vdcgen-generated",
        ".ci/run builds the crate for thumbv7em-none-eabihf in both precisions",
    ),
    (
        "VDCGEN_PRECISION=f32 cargo build",
        ".ci/run builds the crate for thumbv7em-none-eabihf in both precisions",
    ),
    ("cargo doc", ".ci/run builds the documentation with warnings denied"),
    ("cargo bench", "criterion timings; benches/ compiles under `cargo clippy --all-targets`"),
    (
        "python -m mujoco.viewer",
        "opens a window; python/tests/test_mujoco.py loads the same export in MuJoCo (.ci/run)",
    ),
    (
        "vdcgen export fmu",
        "a release build of the FMU's binary (minutes); .ci/run exports the three FMUs and python/tests/test_fmu.py checks them",
    ),
];

fn vdcgen(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vdcgen"))
        .args(args)
        .current_dir(ROOT)
        .output()
        .expect("run the vdcgen program")
}

/// Every documented command line: `vdcgen`'s are run from the repository root (where the
/// documents' paths are relative to) and must exit 0.
#[test]
fn every_documented_command_runs() {
    std::fs::create_dir_all(Path::new(ROOT).join("vdcgen-out")).expect("vdcgen-out/");
    let ci = read(&Path::new(ROOT).join(".ci/run"));
    let (mut ran, mut skipped) = (0, 0);
    for doc in documents().iter().filter(|d| !is_reference_note(d)) {
        for (start, block) in blocks(&read(doc), "sh") {
            for line in command_lines(&block) {
                let at = format!("{}:{start}: `{line}`", doc.display());
                let w = words(&line);
                if let ["cargo", "run", "--release", rest @ ..] = w.as_slice() {
                    if !rest.first().is_some_and(|a| a.starts_with("--example")) {
                        let args = rest.strip_prefix(&["--"]).unwrap_or(rest);
                        let o = vdcgen(args);
                        assert!(
                            o.status.success(),
                            "{at} exited with {}:\n{}{}",
                            o.status,
                            String::from_utf8_lossy(&o.stdout),
                            String::from_utf8_lossy(&o.stderr)
                        );
                        ran += 1;
                        continue;
                    }
                }
                match NOT_RUN_HERE.iter().find(|(prefix, _)| line.starts_with(prefix)) {
                    Some(_) => skipped += 1,
                    None if ci.contains(&line) => skipped += 1,
                    None => panic!("{at}: neither run here, nor in .ci/run, nor listed in NOT_RUN_HERE"),
                }
            }
        }
    }
    eprintln!("documented commands: {ran} run, {skipped} checked elsewhere");
    assert!(ran >= 15, "only {ran} documented vdcgen command lines found");
}

#[test]
fn command_lines_are_parsed_like_a_shell() {
    let block = "# a comment\ncargo run --release -- eval \\\n    --theta 1,2   # why\n\nls -l\n";
    assert_eq!(command_lines(block), ["cargo run --release -- eval --theta 1,2", "ls -l"]);
    let text = "```sh\na\n```\n```rust\nb\n```\n```sh\nc\n```\n";
    assert_eq!(blocks(text, "sh"), [(2, "a\n".to_string()), (8, "c\n".to_string())]);
}

/// `"lift 55.433 kN"`: the README's statement of the forces at home, parsed.
fn readme_home_forces(readme: &str) -> Vec<(String, f64)> {
    let at = readme.find("the default model needs").expect("the README's home forces");
    let sentence = &readme[at..at + readme[at..].find("(strokes").expect("the strokes")];
    sentence
        .split([',', '*'])
        .filter_map(|part| {
            let w: Vec<&str> = part.split_whitespace().collect();
            let i = w.iter().position(|x| *x == "kN")?;
            Some((w[i - 2].to_string(), w[i - 1].replace('−', "-").parse().ok()?))
        })
        .collect()
}

/// The README's forces at home are `vdcgen eval`'s, rounded to the digits printed.
#[test]
fn readme_home_forces_are_evals() {
    let readme = read(&Path::new(ROOT).join("README.md"));
    let stated = readme_home_forces(&readme);
    let o = vdcgen(&["eval", "--theta", "0.7853981633974483,-1.5707963267948966,0.5", "--json"]);
    assert!(o.status.success());
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    let forces: Vec<f64> = json["actuator_forces"]
        .as_array()
        .expect("actuator_forces")
        .iter()
        .map(|v| v.as_f64().expect("a number"))
        .collect();
    let names = ["lift", "tilt", "extension"];
    assert_eq!(stated.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>(), names);
    let agrees = |stated: f64, force: f64| (stated - force / 1e3).abs() <= 0.5e-3;
    for ((name, kn), f) in stated.iter().zip(&forces) {
        assert!(agrees(*kn, *f), "README says {name} {kn} kN, vdcgen eval {f} N");
    }
    // Negative control: one unit in the last printed digit off is refused.
    assert!(!agrees(stated[0].1 + 1e-3, forces[0]));
}

/// The model-file page's error example is, line for line, what `vdcgen check` prints for the
/// file it names.
#[test]
fn the_error_example_is_what_check_prints() {
    let page = read(&Path::new(ROOT).join("docs/model-file.md"));
    let (_, example) = blocks(&page, "text").into_iter().next().expect("the error example");
    let file = example
        .lines()
        .find_map(|l| l.trim().strip_prefix("--> "))
        .and_then(|l| l.split(':').next())
        .expect("the example's file");
    let o = vdcgen(&["check", file]);
    assert_eq!(o.status.code(), Some(2), "a broken model exits 2");
    let printed = String::from_utf8_lossy(&o.stderr).into_owned();
    let contains_in_order = |printed: &str, example: &str| {
        let lines: Vec<&str> = printed.lines().collect();
        let want: Vec<&str> = example.lines().collect();
        lines.windows(want.len()).any(|w| w == want.as_slice())
    };
    assert!(
        contains_in_order(&printed, &example),
        "docs/model-file.md's example:\n{example}\nnot in:\n{printed}"
    );
    // Negative control: a changed line number is not found.
    assert!(!contains_in_order(&printed, &example.replacen(":19:", ":18:", 1)));
}

/// The lines of the guide's `rust,ignore` block under "What the generated code looks like",
/// split at the `...` lines.
fn excerpt_runs(page: &str) -> Vec<Vec<String>> {
    let start = page.find("## What the generated code looks like").expect("the guide's section");
    let block = page[start..].split("```rust,ignore\n").nth(1).expect("the excerpt block");
    let block = block.split("\n```").next().expect("the excerpt's end");
    let mut runs = vec![Vec::new()];
    for line in block.lines() {
        if line.trim() == "..." {
            runs.push(Vec::new());
        } else {
            runs.last_mut().expect("a run").push(line.to_string());
        }
    }
    runs.retain(|r| !r.is_empty());
    runs
}

/// Where `run` starts in `lines` at or after `from`, if it appears there contiguously.
fn find_run(lines: &[&str], run: &[String], from: usize) -> Option<usize> {
    (from..lines.len().saturating_sub(run.len() - 1))
        .find(|&i| run.iter().zip(&lines[i..]).all(|(a, b)| a == b))
}

/// The guide's excerpt of the generated code is the committed snapshot's text: each run of lines
/// between `...` markers appears in `tests/snapshots/iha_manipulator.rs` contiguously, and the
/// runs appear in order.
#[test]
fn the_generated_code_excerpt_is_the_snapshot() {
    let page = read(&Path::new(ROOT).join("docs/rust.md"));
    let snapshot = read(&Path::new(ROOT).join("tests/snapshots/iha_manipulator.rs"));
    let lines: Vec<&str> = snapshot.lines().collect();
    let runs = excerpt_runs(&page);
    assert!(runs.len() >= 3 && runs.iter().map(Vec::len).sum::<usize>() >= 20, "{runs:?}");
    let mut at = 0;
    for run in &runs {
        match find_run(&lines, run, at) {
            Some(i) => at = i + run.len(),
            None => panic!("docs/rust.md's excerpt not in the snapshot (in this order):\n{}", run.join("\n")),
        }
    }
    // Negative control: a changed constant is not found.
    let mut wrong = runs[0].clone();
    wrong[1] = wrong[1].replace("2.0735050579281933", "2.0735050579281934");
    assert_ne!(wrong, runs[0]);
    assert!(find_run(&lines, &wrong, 0).is_none());
}

/// GitHub's anchor of a heading: lower case, punctuation dropped, spaces as `-`.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// The anchors of a Markdown file's headings (outside code blocks).
fn anchors(text: &str) -> Vec<String> {
    let mut inside = false;
    let mut out = Vec::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            inside = !inside;
        } else if !inside && line.starts_with('#') {
            out.push(slug(line.trim_start_matches('#')));
        }
    }
    out
}

/// The targets of the inline links `[text](target)` of a Markdown text, outside code.
fn links(text: &str) -> Vec<String> {
    let mut inside = false;
    let mut out = Vec::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            inside = !inside;
            continue;
        }
        if inside {
            continue;
        }
        let mut rest = line;
        while let Some(i) = rest.find("](") {
            let after = &rest[i + 2..];
            let Some(end) = after.find(')') else { break };
            out.push(after[..end].to_string());
            rest = &after[end..];
        }
    }
    out
}

/// Pages of the guide that another part of the project writes; the links to them are checked once
/// they exist (and this list must then be emptied: see the last assertion).
const PENDING: &[&str] = &[];

#[test]
fn every_relative_link_resolves() {
    let mut checked = 0;
    for doc in documents() {
        let text = read(&doc);
        let dir = doc.parent().expect("a directory");
        for target in links(&text) {
            if target.starts_with("http://") || target.starts_with("https://") {
                continue;
            }
            let (file, anchor) = target.split_once('#').unwrap_or((&target, ""));
            let path = if file.is_empty() { doc.clone() } else { dir.join(file) };
            let rel = path.strip_prefix(ROOT).map(Path::to_path_buf).unwrap_or_else(|_| path.clone());
            let rel = rel.to_string_lossy().replace("docs/../", "");
            if PENDING.contains(&rel.as_str()) {
                continue;
            }
            assert!(path.exists(), "{}: link to {target}: no such file", doc.display());
            if !anchor.is_empty() {
                let anchors = anchors(&read(&path));
                assert!(
                    anchors.iter().any(|a| a == anchor),
                    "{}: link to {target}: no such heading in {anchors:?}",
                    doc.display()
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 30, "only {checked} links checked");
    for page in PENDING {
        assert!(!Path::new(ROOT).join(page).exists(), "{page} exists now: remove it from PENDING");
    }
    // Negative controls: the slug of a heading with code and punctuation, and a missing anchor.
    assert_eq!(slug(" The `controller:` section"), "the-controller-section");
    assert!(!anchors("# A\n```\n# not a heading\n```\n").contains(&"not-a-heading".to_string()));
    assert_eq!(links("[a](b.md) and [c](d.md#e)\n```\n[x](y)\n```"), ["b.md", "d.md#e"]);
}

/// The README is the quick start and one example per use; the rest is the guide.
#[test]
fn the_readme_stays_short() {
    let lines = read(&Path::new(ROOT).join("README.md")).lines().count();
    assert!(lines <= 250, "README.md has {lines} lines (at most ~250: move detail to docs/)");
}

/// A citation of the project's tracker or of how it was built (`issue 12`, `session 4`,
/// `item 8`), which a user cannot look up; `§2.6 item 4` (a numbered list of vdc-control.md) is
/// a reference a user can follow.
fn tracker_citation(text: &str) -> Option<String> {
    let lower = text.to_lowercase();
    for word in ["issue ", "session ", "item "] {
        let mut from = 0;
        while let Some(i) = lower[from..].find(word).map(|i| i + from) {
            from = i + word.len();
            let next_is_digit = lower[from..].starts_with(|c: char| c.is_ascii_digit());
            let before = &lower[..i];
            let section = before.rfind('§').is_some_and(|s| before[s..].chars().count() <= 8);
            if next_is_digit && !section {
                let line = text[..i].lines().count();
                return Some(format!(
                    "line {line}: {}",
                    text.lines().nth(line.saturating_sub(1)).unwrap_or("")
                ));
            }
        }
    }
    None
}

#[test]
fn no_page_cites_the_tracker() {
    for doc in documents().iter().filter(|d| !is_reference_note(d)) {
        if let Some(hit) = tracker_citation(&read(doc)) {
            panic!("{}: {hit}", doc.display());
        }
    }
    // Negative controls.
    assert!(tracker_citation("as issue 12 asked").is_some());
    assert!(tracker_citation("# The plant's joint damping (session 4).").is_some());
    assert!(tracker_citation("x\n(item 8: exact)").is_some());
    assert!(tracker_citation("vdc-control.md §2.6 item 4").is_none());
}

/// Every text file a user reads or builds (sources, the model files, the generated code's
/// snapshot, scripts), outside build outputs: what `no_source_cites_the_tracker` sweeps.
fn source_files(root: &Path) -> Vec<PathBuf> {
    const SKIP: [&str; 5] = ["wip", "vdcgen-out", ".git", "artifacts", "node_modules"];
    const TEXT: [&str; 11] = ["rs", "md", "yaml", "yml", "toml", "py", "c", "h", "sh", "dict", "txt"];
    let skipped = |e: &walkdir::DirEntry| {
        let name = e.file_name().to_string_lossy();
        e.file_type().is_dir() && (SKIP.contains(&name.as_ref()) || name.starts_with("target"))
    };
    walkdir::WalkDir::new(root)
        .into_iter()
        .filter_entry(|e| !skipped(e))
        .filter_map(Result::ok)
        .map(walkdir::DirEntry::into_path)
        .filter(|p| {
            p.is_file()
                && (p.extension().is_some_and(|e| TEXT.contains(&e.to_string_lossy().as_ref()))
                    || p.parent().and_then(Path::file_name).is_some_and(|d| d == ".ci"))
        })
        .collect()
}

/// Code comments and model files reach users too (the generated code's docs, `model.yaml`
/// itself): no tracker citations there either. This file holds the negative controls.
#[test]
fn no_source_cites_the_tracker() {
    let files = source_files(Path::new(ROOT));
    assert!(files.len() > 150, "only {} files found", files.len());
    let this = Path::new(ROOT).join(file!().trim_start_matches("./"));
    let mut hits = Vec::new();
    for f in files.iter().filter(|f| **f != this && !is_reference_note(f)) {
        let Ok(text) = std::fs::read_to_string(f) else { continue };
        if let Some(hit) = tracker_citation(&text) {
            hits.push(format!("{}: {hit}", f.display()));
        }
    }
    assert!(hits.is_empty(), "tracker citations:\n{}", hits.join("\n"));
    assert!(files.iter().any(|f| f.ends_with("model.yaml")) && files.iter().any(|f| f.ends_with(".ci/run")));
}
