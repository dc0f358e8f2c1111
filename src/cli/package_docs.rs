//! `ascent package-docs DIR` (hidden): the man pages and shell completions, generated from the
//! clap definitions of this binary so that they never disagree with `--help`. The Debian package
//! (scripts/build-deb.sh) runs it; it is a subcommand rather than a build script so that an
//! ordinary build neither runs nor waits for it.

use std::path::PathBuf;

use anyhow::Context;
use clap::CommandFactory;
use clap_complete::Shell;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Folder to write `man/ascent.1`, `man/ascent-SUBCOMMAND.1` and `completions/` into.
    pub dir: PathBuf,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let man = a.dir.join("man");
    let completions = a.dir.join("completions");
    for d in [&man, &completions] {
        std::fs::create_dir_all(d).with_context(|| format!("creating {}", d.display()))?;
    }
    let cmd = super::Cli::command();
    // One page per subcommand, as git and cargo ship theirs: `man ascent-watch`.
    clap_mangen::generate_to(cmd.clone(), &man)
        .with_context(|| format!("writing the man pages into {}", man.display()))?;
    for shell in [Shell::Bash, Shell::Zsh, Shell::Fish] {
        clap_complete::generate_to(shell, &mut cmd.clone(), "ascent", &completions).with_context(
            || {
                format!(
                    "writing the {shell} completions into {}",
                    completions.display()
                )
            },
        )?;
    }
    eprintln!(
        "wrote the man pages into {} and the completions into {}",
        man.display(),
        completions.display()
    );
    Ok(())
}
