//! Gives `talus --version` the commit it was built from, when built from a git checkout.

fn main() {
    let commit = std::process::Command::new("git")
        .args(["rev-parse", "--short=12", "HEAD"])
        .output()
        .ok()
        .filter(|out| out.status.success())
        .and_then(|out| String::from_utf8(out.stdout).ok())
        .map_or_else(|| "commit unknown".to_owned(), |c| c.trim().to_owned());
    println!("cargo:rustc-env=TALUS_COMMIT={commit}");
    // a new commit moves HEAD's branch, or HEAD itself when detached
    for path in [
        "../../.git/HEAD",
        "../../.git/refs/heads",
        "../../.git/packed-refs",
    ] {
        println!("cargo:rerun-if-changed={path}");
    }
}
