//! Records the git commit the binary is built from (`SHATTER_COMMIT`), so
//! that every run directory and collected table names the code that made it.
//! "unknown" outside a git checkout; a "-dirty" suffix when tracked files
//! differ from the commit.

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    let commit = git(&["rev-parse", "--short=12", "HEAD"]);
    let dirty =
        git(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
    let value = match commit {
        Some(c) if dirty => format!("{c}-dirty"),
        Some(c) => c,
        None => "unknown".to_string(),
    };
    println!("cargo:rustc-env=SHATTER_COMMIT={value}");
    if let Some(top) = git(&["rev-parse", "--show-toplevel"]) {
        for file in ["HEAD", "index"] {
            println!("cargo:rerun-if-changed={top}/.git/{file}");
        }
        // An edit of any crate makes the tree dirty (cargo scans a directory
        // for changes): without this, a build after an edit kept the clean
        // commit of the build before it.
        println!("cargo:rerun-if-changed={top}/crates");
        if let Some(head) = git(&["symbolic-ref", "-q", "HEAD"]) {
            println!("cargo:rerun-if-changed={top}/.git/{head}");
        }
    }
    println!("cargo:rerun-if-changed=build.rs");
}
