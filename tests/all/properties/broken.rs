//! Broken inputs: mutations of valid model files and random bytes never panic the loader, and
//! the fuzz target's regression inputs replay in child processes.

use super::*;

/// The valid texts mutations start from: the shipped models and a few random ones.
pub(super) fn seeds_for_mutation() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out = vec![std::fs::read_to_string(root.join("model.yaml")).expect("model.yaml")];
    let mut files: Vec<PathBuf> = std::fs::read_dir(root.join("tests/models"))
        .map(|d| d.filter_map(Result::ok).map(|e| e.path()).collect())
        .unwrap_or_default();
    files.sort();
    for p in files.iter().filter(|p| p.extension().is_some_and(|e| e == "yaml")) {
        out.push(std::fs::read_to_string(p).expect("test model"));
    }
    for seed in 0..6 {
        out.push(seeded_model(500 + seed, 0.0).yaml);
    }
    out
}

pub(super) const NASTY_VALUES: &[&str] = &[
    "1e308",
    "-1e308",
    "1e309",
    "-1e400",
    "1.7976931348623157e308",
    "4.9e-324",
    "1e-320",
    "0",
    "-0",
    "-1",
    ".nan",
    ".NaN",
    "NaN",
    "nan",
    "\"nan\"",
    ".inf",
    "-.inf",
    "inf",
    "\"inf\"",
    "\"1/0\"",
    "\"0/0\"",
    "\"sqrt(-1)\"",
    "\"acos(2)\"",
    "\"1e308 * 10\"",
    "\"-(-(-(-1)))\"",
    "\"2 ^ 2000\"",
    "\"pi ^ pi ^ pi ^ pi\"",
    "\"atan2(0, 0)\"",
    "\"x\"",
    "\"undefined_constant\"",
    "\"deg deg\"",
    "\"(\"",
    "\")\"",
    "\"1 +\"",
    "\"sin()\"",
    "\"sin(1, 2, 3)\"",
    "\"€\"",
    "~",
    "null",
    "true",
    "[]",
    "{}",
    "[1, 2]",
    "[1, 2, 3, 4]",
    "[[1, 2, 3], [4, 5, 6]]",
    "\"\"",
    "''",
    "!!binary aGVsbG8=",
    "&a 1",
    "*a",
    "99999999999999999999999999999999",
    "0x10",
    "0o17",
    "1_000",
    "+.5",
    "1e",
    "--1",
];

/// One random mutation of `text`.
pub(super) fn mutate(d: &mut Draw, text: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    if lines.is_empty() {
        lines.push(String::new());
    }
    let n = lines.len();
    match d.below(11) {
        0 => {
            let k = d.below(n);
            lines.remove(k);
        }
        1 => {
            let k = d.below(n);
            let l = lines[k].clone();
            lines.insert(k, l);
        }
        2 => {
            // Swap the values of two `key: value` lines.
            let (a, b) = (d.below(n), d.below(n));
            let split = |l: &str| l.find(": ").map(|i| (l[..i + 2].to_string(), l[i + 2..].to_string()));
            if let (Some((ka, va)), Some((kb, vb))) = (split(&lines[a]), split(&lines[b])) {
                lines[a] = ka + &vb;
                lines[b] = kb + &va;
            }
        }
        3 => {
            // Replace a value by a nasty one.
            let k = d.below(n);
            let v = *d.pick(NASTY_VALUES);
            if let Some(i) = lines[k].find(": ") {
                lines[k] = format!("{}{v}", &lines[k][..i + 2]);
            } else if let Some(i) = lines[k].find('[') {
                lines[k] = format!("{}[{v}, {v}, {v}]", &lines[k][..i]);
            } else {
                lines[k] = format!("{}{v}", lines[k]);
            }
        }
        4 => {
            // Replace one number inside a line by a nasty value.
            let k = d.below(n);
            let l = &lines[k];
            if let Some(i) = l.find(|c: char| c.is_ascii_digit()) {
                let j = l[i..]
                    .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e'))
                    .map_or(l.len(), |j| i + j);
                let v = *d.pick(NASTY_VALUES);
                lines[k] = format!("{}{v}{}", &l[..i], &l[j..]);
            }
        }
        5 => {
            // Random bytes (as chars) at a random place.
            let k = d.below(n);
            let count = 1 + d.below(8);
            let mut s: String = lines[k].clone();
            for _ in 0..count {
                let c = match d.below(4) {
                    0 => char::from(d.below(128) as u8),
                    1 => *d.pick(&[
                        ':', '-', '[', ']', '{', '}', '"', '\'', '#', '&', '*', '!', '|', '>', '%', '@', '`',
                        '\t',
                    ]),
                    2 => char::from_u32(0x80 + d.below(0x2_0000) as u32).unwrap_or('\u{fffd}'),
                    _ => *d.pick(&['\u{0}', '\u{feff}', '\u{2028}', '\u{202e}', '\r']),
                };
                let at =
                    s.char_indices().map(|(i, _)| i).nth(d.below(s.chars().count() + 1)).unwrap_or(s.len());
                s.insert(at, c);
            }
            lines[k] = s;
        }
        6 => {
            // Deep nesting in a value: flow sequences, flow mappings or block mappings.
            let k = d.below(n);
            let depth = [10, 100, 127, 128, 129, 200, 1000, 5000][d.below(8)];
            let nest = match d.below(4) {
                0 => "[".repeat(depth) + &"]".repeat(depth),
                1 => "{a: ".repeat(depth) + "1" + &"}".repeat(depth),
                2 => format!("\"{}1{}\"", "(".repeat(depth), ")".repeat(depth)),
                _ => format!("\"{}1\"", "-".repeat(depth)),
            };
            if let Some(i) = lines[k].find(": ") {
                lines[k] = format!("{}{nest}", &lines[k][..i + 2]);
            } else {
                let indent: String = lines[k].chars().take_while(|c| *c == ' ').collect();
                let mut block = String::new();
                for level in 0..depth.min(300) {
                    block.push_str(&format!("{}{}k{level}:\n", indent, " ".repeat(level)));
                }
                lines[k] = block;
            }
        }
        7 => {
            // Shift the indentation of a line.
            let k = d.below(n);
            lines[k] =
                if d.chance(0.5) { format!("  {}", lines[k]) } else { lines[k].trim_start().to_string() };
        }
        8 => {
            // Truncate the text.
            let k = d.below(n);
            lines.truncate(k);
        }
        9 => {
            // Move a block of lines.
            let (a, len) = (d.below(n), 1 + d.below(6));
            let block: Vec<String> = lines.drain(a..(a + len).min(n)).collect();
            let at = d.below(lines.len() + 1);
            for (o, l) in block.into_iter().enumerate() {
                lines.insert(at + o, l);
            }
        }
        _ => {
            // A long value.
            let k = d.below(n);
            let v = "9".repeat(1 + d.below(5000));
            if let Some(i) = lines[k].find(": ") {
                lines[k] = format!("{}{v}", &lines[k][..i + 2]);
            }
        }
    }
    lines.join("\n")
}

#[test]
pub(super) fn broken_inputs_never_panic() {
    let start = std::time::Instant::now();
    let seeds = seeds_for_mutation();
    // (cases, still loaded, rejected); the first mutants that still load go through the whole
    // fuzz pipeline too.
    let counts = std::cell::Cell::new((0, 0, 0));
    let count = |loaded: bool| {
        let (c, l, r) = counts.get();
        counts.set(if loaded { (c + 1, l + 1, r) } else { (c + 1, l, r + 1) });
    };
    sweep("mutated models", 0, 800, |d| {
        let mut text = d.pick(&seeds).clone();
        for _ in 0..1 + d.below(3) {
            text = mutate(d, &text);
        }
        match catch_unwind(|| Model::from_str_named(&text, "broken.yaml")) {
            Ok(Ok(_)) => {
                count(true);
                if counts.get().1 <= 25 {
                    if let Err(p) = catch_unwind(|| fuzz_pipeline(text.as_bytes())) {
                        panic!(
                            "a mutated model loads, then the pipeline panics: {}\n--- input ---\n{text}",
                            panic_message(&*p)
                        );
                    }
                }
            }
            Ok(Err(e)) => {
                let msg = e.to_string();
                assert!(
                    msg.starts_with("error:"),
                    "message does not start with `error:`:\n{msg}\n--- input ---\n{text}"
                );
                for err in &e.0 {
                    assert!(!err.message.is_empty(), "empty error message\n--- input ---\n{text}");
                }
                count(false);
            }
            Err(p) => panic!("Model::from_str_named panicked: {}\n--- input ---\n{text}", panic_message(&*p)),
        }
        Ok(())
    });
    // Raw random bytes, lossily decoded, too.
    sweep("random bytes", 0, 300, |d| {
        let len = d.below(400);
        let bytes: Vec<u8> = (0..len).map(|_| d.below(256) as u8).collect();
        let text = String::from_utf8_lossy(&bytes).into_owned();
        match catch_unwind(|| Model::from_str_named(&text, "bytes.yaml")) {
            Ok(Ok(_)) => count(true),
            Ok(Err(e)) => {
                assert!(e.to_string().starts_with("error:"), "{e}\n{bytes:?}");
                count(false);
            }
            Err(p) => panic!("Model::from_str_named panicked: {}\n{bytes:?}", panic_message(&*p)),
        }
        Ok(())
    });
    let (cases, loaded, rejected) = counts.get();
    eprintln!(
        "broken inputs: {cases} cases, {loaded} still loaded, {rejected} rejected, {:.1} s",
        start.elapsed().as_secs_f64()
    );
    assert_eq!(cases, 1100, "every case ran");
}

// ---------------------------------------------------------------------------------------------
// Fuzz regressions
// ---------------------------------------------------------------------------------------------

/// What the fuzz target `parse_validate_generate` (fuzz/fuzz_targets/) runs:
/// [`harness::check_bytes`]. Panics on a finding, as the fuzz target does.
pub(super) fn fuzz_pipeline(bytes: &[u8]) {
    if let Err(e) = harness::check_bytes(bytes, "fuzz.yaml") {
        assert!(!e.is_finding(), "{e}");
    }
}

/// The child side of [`fuzz_regressions_replay`]: runs one file when `VDCGEN_FUZZ_REPLAY`
/// names it, and does nothing otherwise.
#[test]
pub(super) fn fuzz_regression_child() {
    if let Ok(path) = std::env::var("VDCGEN_FUZZ_REPLAY") {
        let bytes = std::fs::read(&path).expect("regression file");
        fuzz_pipeline(&bytes);
    }
}

/// The test harness's name of [`fuzz_regression_child`]: its module path within the test binary
/// (`properties::fuzz_regression_child`), without the crate's name.
pub(super) fn child_test_name() -> String {
    let module = module_path!().split_once("::").map_or("", |(_, m)| m);
    format!("{module}::fuzz_regression_child").trim_start_matches("::").to_string()
}

/// The inputs in `dir` (every file but `*.md`), sorted; an error when the folder cannot be read
/// or holds none, so that a moved or emptied corpus fails the replay instead of passing it.
pub(super) fn regression_files(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let entries = std::fs::read_dir(dir).map_err(|e| format!("cannot read {}: {e}", dir.display()))?;
    let mut files = Vec::new();
    for entry in entries {
        let path = entry.map_err(|e| format!("cannot read {}: {e}", dir.display()))?.path();
        if path.is_file() && path.extension().is_none_or(|e| e != "md") {
            files.push(path);
        }
    }
    files.sort();
    if files.is_empty() {
        return Err(format!("{} holds no fuzz regression input", dir.display()));
    }
    Ok(files)
}

#[test]
pub(super) fn regression_files_refuse_a_missing_or_empty_folder() {
    let scratch = std::env::temp_dir().join(format!("vdcgen-fuzz-regressions-{}", std::process::id()));
    let missing = scratch.join("missing");
    assert!(regression_files(&missing).unwrap_err().starts_with("cannot read"));
    std::fs::create_dir_all(&scratch).expect("a scratch folder");
    std::fs::write(scratch.join("README.md"), "not an input").expect("write");
    assert!(regression_files(&scratch).unwrap_err().ends_with("holds no fuzz regression input"));
    std::fs::write(scratch.join("case.yaml"), "x: 1").expect("write");
    assert_eq!(regression_files(&scratch), Ok(vec![scratch.join("case.yaml")]));
    std::fs::remove_dir_all(&scratch).ok();
}

#[test]
pub(super) fn fuzz_regressions_replay() {
    if std::env::var_os("VDCGEN_FUZZ_REPLAY").is_some() {
        return;
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz_regressions");
    let files = regression_files(&dir).unwrap_or_else(|e| panic!("{e}"));
    let exe = std::env::current_exe().expect("test binary");
    let mut failed = Vec::new();
    for f in &files {
        let out = std::process::Command::new(&exe)
            .args(["--exact", &child_test_name(), "--nocapture", "--test-threads=1"])
            .env("VDCGEN_FUZZ_REPLAY", f)
            .output()
            .expect("run the test binary");
        if !out.status.success() {
            let stderr = String::from_utf8_lossy(&out.stderr);
            let why: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).take(6).collect();
            failed.push(format!("{} ({}):\n    {}", f.display(), out.status, why.join("\n    ")));
        }
    }
    eprintln!("fuzz regressions: {} replayed, {} failed", files.len(), failed.len());
    assert!(failed.is_empty(), "fuzz regressions that still crash:\n{}", failed.join("\n"));
}
