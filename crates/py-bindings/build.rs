//! Embeds the git revision the extension was built from, and whether the checkout had local
//! changes then, when the source is a git checkout (results record both).

fn git(args: &[&str]) -> Option<String> {
    std::process::Command::new("git")
        .args(args)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| String::from_utf8(o.stdout).ok())
}

fn main() {
    let revision = git(&["rev-parse", "HEAD"]).map(|s| s.trim().to_owned());
    // Tracked files only: build products and virtual environments are not the source.
    let dirty = git(&["status", "--porcelain", "--untracked-files=no"]).map(|s| !s.is_empty());
    println!(
        "cargo:rustc-env=DUALARM_GIT_REVISION={}",
        revision.unwrap_or_default()
    );
    println!(
        "cargo:rustc-env=DUALARM_GIT_DIRTY={}",
        dirty.map_or("unknown", |d| if d { "true" } else { "false" })
    );
    println!("cargo:rerun-if-changed=../../.git/HEAD");
    println!("cargo:rerun-if-changed=../../.git/refs");
    println!("cargo:rerun-if-changed=../../.git/index");
    // Any edit to the sources changes the flag; cargo scans these folders for changes.
    for dir in [
        "../../crates",
        "../../python",
        "../../Cargo.toml",
        "../../pyproject.toml",
    ] {
        println!("cargo:rerun-if-changed={dir}");
    }
}
