//! Printing diagnostics as `file:line:col: severity: message`.

use std::io::Write;

use fap_format::fap::Diagnostic;

/// Writes one diagnostic line for `name`.
///
/// # Errors
/// Writing fails.
pub fn print(out: &mut impl Write, name: &str, d: &Diagnostic) -> std::io::Result<()> {
    if d.pos.line == 0 {
        writeln!(out, "{name}: {}: {}", d.severity, d.message)
    } else {
        writeln!(
            out,
            "{name}:{}:{}: {}: {}",
            d.pos.line, d.pos.column, d.severity, d.message
        )
    }
}

/// "1 error", "2 warnings".
pub fn count(n: usize, what: &str) -> String {
    if n == 1 {
        format!("1 {what}")
    } else {
        format!("{n} {what}s")
    }
}
