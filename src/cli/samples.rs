use anyhow::Context;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Args)]
pub(crate) struct MakeSamplesArgs {
    /// Folder to write the capture folder into (created if needed; only the files
    /// the generator makes are overwritten).
    #[arg(default_value = "samples")]
    pub out: PathBuf,
}

pub(super) fn run(args: &MakeSamplesArgs) -> anyhow::Result<ExitCode> {
    let written = furi::synth::write_samples(&args.out)
        .with_context(|| format!("{}: cannot write the samples", args.out.display()))?;
    say_written(&written, &args.out);
    Ok(ExitCode::SUCCESS)
}

/// One line: how many files, how large, where.
fn say_written(written: &[PathBuf], dir: &std::path::Path) {
    let bytes: u64 = written
        .iter()
        .filter_map(|p| std::fs::metadata(p).ok())
        .map(|m| m.len())
        .sum();
    println!(
        "wrote {} files ({:.1} MB) to {}",
        written.len(),
        bytes as f64 / 1e6,
        dir.display()
    );
}

#[derive(Debug, Args)]
pub(crate) struct MakeCorpusArgs {
    /// Folder to write into: OUT/dev and OUT/test, each a capture folder with its
    /// ground_truth.json (created if needed; only the files the generator makes are
    /// overwritten).
    pub out: PathBuf,
    /// Write only this split.
    #[arg(long, value_parser = ["dev", "test"])]
    pub split: Option<String>,
    /// A smaller corpus (what `cargo test` measures).
    #[arg(long)]
    pub small: bool,
    /// The folder of the real takes the real-motion cases are cut from (default: the
    /// repository's tests/data/real, where this binary was built).
    #[arg(long, value_name = "DIR")]
    pub real: Option<PathBuf>,
    /// Takes of every teacher furi of the synthetic stories (more than one: the
    /// teacher's band, `NN_<furi>.take2.csv`, ...).
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=9))]
    pub teacher_takes: u32,
    /// Synthetic stories per split, instead of the corpus's five (the first five are
    /// the corpus's own, the rest new ones: a larger dev split to try things on).
    #[arg(long, value_name = "N", conflicts_with = "small", value_parser = clap::value_parser!(u32).range(1..=200))]
    pub stories: Option<u32>,
    /// Real-motion cases per real take, instead of the corpus's three.
    #[arg(long, value_name = "N", conflicts_with = "small", value_parser = clap::value_parser!(u32).range(1..=50))]
    pub real_cases: Option<u32>,
    /// Short pauses between furi: a ma of 0.1-0.35 s and a hold of 0.1-0.3 s
    /// instead of 0.4-1.2 s and 0.2-0.8 s (the stories otherwise the same): another
    /// shape to try a boundary rule on, which a cut and a short ma must not fool.
    #[arg(long)]
    pub short_pauses: bool,
}

pub(super) fn run_corpus(args: &MakeCorpusArgs) -> anyhow::Result<ExitCode> {
    use furi::synth::corpus::{Pauses, Shape, Size, Split, write_corpus_shaped};
    let real = args.real.clone().unwrap_or_else(|| {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/real")
    });
    let mut size = if args.small { Size::SMALL } else { Size::FULL };
    if let Some(n) = args.stories {
        size.stories = n as usize;
    }
    if let Some(n) = args.real_cases {
        size.real_cases = n as usize;
    }
    for split in [Split::Dev, Split::Test] {
        if args.split.as_deref().is_some_and(|s| s != split.name()) {
            continue;
        }
        let dir = args.out.join(split.name());
        let shape = Shape {
            teacher_takes: args.teacher_takes,
            pauses: if args.short_pauses {
                Pauses::Short
            } else {
                Pauses::Corpus
            },
        };
        let written = write_corpus_shaped(&dir, split, size, &real, shape)
            .map_err(|e| anyhow::anyhow!("{}: cannot write the corpus: {e}", dir.display()))?;
        say_written(&written, &dir);
    }
    Ok(ExitCode::SUCCESS)
}
