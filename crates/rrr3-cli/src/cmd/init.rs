//! `rrr3 init`: the paper's scenario as a commented TOML file.

use std::path::Path;

use anyhow::{Context, Result, bail};
use rrr3_sim::PAPER_TEMPLATE;

pub(crate) fn cmd_init(file: &Path, force: bool) -> Result<()> {
    if file == Path::new("-") {
        print!("{PAPER_TEMPLATE}");
        return Ok(());
    }
    if file.exists() && !force {
        bail!("{} exists; use --force to overwrite", file.display());
    }
    std::fs::write(file, PAPER_TEMPLATE).with_context(|| format!("writing {}", file.display()))?;
    eprintln!(
        "rrr3: wrote the paper's scenario to {}; run it with `rrr3 run --config {}`",
        file.display(),
        file.display()
    );
    Ok(())
}
