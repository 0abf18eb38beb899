//! Every C block of the README and the user guide (`docs/`) is a complete program: compiled with
//! the system C compiler against the static library, with warnings as errors, and run; it must
//! exit 0. So the documented C cannot drift from the header.
// The link line (`-lm -lpthread -ldl`, `lib….a`) is the Unix one; CI runs on Linux.
#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::Command;

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("ffi/ in the workspace").to_path_buf()
}

/// The static library `cargo test` built with this test, beside the test executable.
fn static_library() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let lib = exe.with_file_name("libvdcgen_ffi.a");
    assert!(lib.exists(), "static library {} not built", lib.display());
    lib
}

/// The fenced blocks of `text` whose info string is `lang`, with the line each starts on.
fn blocks(text: &str, lang: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut open: Option<(usize, String)> = None;
    for (i, line) in text.lines().enumerate() {
        let fence = line.trim_start().strip_prefix("```");
        match (&mut open, fence) {
            (None, Some(info)) if info.trim() == lang => open = Some((i + 1, String::new())),
            (None, Some(_)) => open = Some((0, String::new())), // another language: skipped
            (Some(_), Some(_)) => {
                let (start, body) = open.take().expect("an open block");
                if start > 0 {
                    out.push((start, body));
                }
            }
            (Some((_, body)), None) => {
                body.push_str(line);
                body.push('\n');
            }
            (None, None) => {}
        }
    }
    out
}

/// The README and the guide's own pages (not the reference notes copied unchanged).
fn documents() -> Vec<PathBuf> {
    let root = workspace_root();
    let mut docs = vec![root.join("README.md")];
    let mut pages: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .expect("docs/")
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    pages.sort();
    docs.extend(pages);
    docs
}

#[test]
fn every_documented_c_block_compiles_and_runs() {
    let root = workspace_root();
    let lib = static_library();
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("docs_c");
    std::fs::create_dir_all(&dir).expect("scratch directory");
    let mut compiled = 0;
    for doc in documents() {
        let text = std::fs::read_to_string(&doc).expect("read a document");
        for (line, code) in blocks(&text, "c") {
            let name = format!("{}_{line}", doc.file_stem().unwrap().to_string_lossy());
            let (src, exe) = (dir.join(format!("{name}.c")), dir.join(&name));
            std::fs::write(&src, &code).expect("write the block");
            let compile = Command::new(&cc)
                .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-I"])
                .arg(root.join("ffi/include"))
                .arg(&src)
                .arg(&lib)
                .args(["-lm", "-lpthread", "-ldl", "-o"])
                .arg(&exe)
                .output()
                .unwrap_or_else(|e| panic!("cannot run the C compiler `{cc}` ({e}): install one or set CC"));
            let at = format!("{}:{line}", doc.display());
            assert!(
                compile.status.success(),
                "{at}: `{cc}` failed:\n{}",
                String::from_utf8_lossy(&compile.stderr)
            );
            let run = Command::new(&exe).output().expect("run the compiled block");
            assert!(
                run.status.success(),
                "{at}: exited with {}:\n{}{}",
                run.status,
                String::from_utf8_lossy(&run.stdout),
                String::from_utf8_lossy(&run.stderr)
            );
            compiled += 1;
        }
    }
    // The README has one, docs/c.md another: a parser that found none would pass vacuously.
    assert!(compiled >= 2, "only {compiled} C blocks found");
}

#[test]
fn the_block_parser_finds_only_c_blocks() {
    let text = "a\n```c\nint x;\n```\n```sh\nls\n```\n```c\nint y;\n```\n";
    let found = blocks(text, "c");
    assert_eq!(found, vec![(2, "int x;\n".to_string()), (8, "int y;\n".to_string())]);
    assert!(blocks("```cpp\nint z;\n```\n", "c").is_empty());
}
