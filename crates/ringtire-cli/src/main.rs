//! `ringtire`: the command line of the ringtire tire model (Appl. Sci. 2018, 8, 2064, corrected per
//! the project's docs/MODEL.md). Every subcommand prints `error: <cause>` on one line and exits
//! with a non-zero code on failure: 1 = the work failed (bad file, invalid parameter, solver),
//! 2 = the command line itself is wrong (unknown option, unparsable value, a value out of its
//! range, refused by the parameter set (`--set`) or contradicting another option:
//! `common::UsageError`).

use std::process::ExitCode;

use clap::Parser;

mod args;
mod cmd;
mod common;
mod reference;

/// The stream and OS error of a failed `print!`/`println!` (or `eprint!`): std reports a write error on the
/// standard streams (closed pipe, full disk) by panicking with "failed printing to stdout: ...".
fn stream_failure(payload: &(dyn std::any::Any + Send)) -> Option<String> {
    let msg = payload
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| payload.downcast_ref::<&str>().copied())?;
    ["stdout", "stderr"].iter().find_map(|stream| {
        msg.strip_prefix(&format!("failed printing to {stream}: "))
            .map(|os| format!("{stream}: {os}"))
    })
}

/// One `error: ...` line on stderr; a stderr that cannot be written to is ignored (the exit code
/// still says it failed).
fn report(msg: &str) -> ExitCode {
    use std::io::Write as _;
    let _ = writeln!(std::io::stderr(), "error: {}", msg.replace('\n', " "));
    ExitCode::from(1)
}

fn main() -> ExitCode {
    // Every subcommand prints with print!/println!; a failed write to stdout is caught here, once
    // for all of them, and reported as an error (exit 1) instead of std's panic message.
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if stream_failure(info.payload()).is_none() {
            default_hook(info);
        }
    }));
    let cli = match args::Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion)
                || e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            {
                // help asked for goes to stdout (the help of a bare `ringtire` to stderr)
                if e.kind() != ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
                    && common::stdout_is_closed()
                {
                    return report("cannot write to stdout: it is closed (bad file descriptor)");
                }
                if let Err(w) = e.print() {
                    return report(&format!("cannot write to stdout: {w}"));
                }
                return if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                    ExitCode::from(2)
                } else {
                    ExitCode::SUCCESS
                };
            }
            // One line: clap's first line already starts with "error: ".
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("error: bad command line");
            use std::io::Write as _;
            let _ = writeln!(std::io::stderr(), "{first} (see `ringtire --help`)");
            return ExitCode::from(2);
        }
    };
    // A closed stdout swallows writes silently: refuse before any work, in every subcommand.
    if common::stdout_is_closed() {
        return report("cannot write to stdout: it is closed (bad file descriptor)");
    }
    let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        cmd::run(cli)?;
        // Output still buffered (a last line without newline) must reach its file too.
        use std::io::Write as _;
        std::io::stdout()
            .flush()
            .map_err(|e| anyhow::anyhow!("cannot write to stdout: {e}"))
    }));
    match run {
        Ok(Ok(())) => ExitCode::SUCCESS,
        // `{:#}` joins the context chain on one line: "reading X: line 3: ...".
        // An unusable option value is a bad command line (exit 2), as clap's own errors.
        Ok(Err(e)) if e.chain().any(|c| c.is::<common::UsageError>()) => {
            use std::io::Write as _;
            let msg = format!("{e:#}").replace('\n', " ");
            let _ = writeln!(std::io::stderr(), "error: {msg} (see `ringtire --help`)");
            ExitCode::from(2)
        }
        Ok(Err(e)) => report(&format!("{e:#}")),
        Err(payload) => match stream_failure(payload.as_ref()) {
            Some(what) => report(&format!("cannot write to {what}")),
            None => std::panic::resume_unwind(payload),
        },
    }
}
