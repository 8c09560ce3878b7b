//! The `talus` binary.

fn main() -> std::process::ExitCode {
    quiet_headless_vulkan();
    match talus_cli::main() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::from(talus_cli::exit_code(&e))
        }
    }
}

/// Mesa's Vulkan drivers look for a Wayland display in `XDG_RUNTIME_DIR` when the renderer
/// starts, and on a headless machine without it print "error: XDG_RUNTIME_DIR is invalid or
/// not set in the environment." for a renderer that needs no display. Pointing it at the
/// temporary folder, where no display is found, keeps the message away.
#[allow(unsafe_code)]
fn quiet_headless_vulkan() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        // SAFETY: the first thing `main` does, while this is the only thread: no other
        // thread reads or writes the environment meanwhile.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir()) };
    }
}
