//! Command-line flags that choose where a recording goes, after rerun's own convention.

use std::path::PathBuf;

/// The gRPC proxy a local rerun viewer listens on by default.
pub const DEFAULT_CONNECT_URL: &str = "rerun+http://127.0.0.1:9876/proxy";

/// Where to send a rerun recording: `--save FILE.rrd`, `--spawn` or `--connect [URL]`, at
/// most one of them; with none, nothing is recorded.
///
/// `--connect` takes an optional URL, so write it after the positional arguments or as
/// `--connect=URL`.
#[derive(Debug, Clone, Default, PartialEq, Eq, clap::Args)]
pub struct RerunArgs {
    /// Save a rerun recording to this .rrd file (open it with `rerun FILE.rrd`).
    #[arg(long, value_name = "FILE.rrd", conflicts_with_all = ["spawn", "connect"])]
    pub save: Option<PathBuf>,
    /// Start a rerun viewer (the `rerun` binary on PATH) and stream the recording to it.
    #[arg(long, conflicts_with = "connect")]
    pub spawn: bool,
    /// Stream the recording to a running rerun viewer [default URL:
    /// rerun+http://127.0.0.1:9876/proxy].
    #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = DEFAULT_CONNECT_URL)]
    pub connect: Option<String>,
}

/// The one sink [`RerunArgs`] chose.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RerunSink {
    /// Write an .rrd file.
    Save(PathBuf),
    /// Spawn a viewer and stream to it.
    Spawn,
    /// Stream to a viewer at this gRPC proxy URL.
    Connect(String),
}

impl RerunArgs {
    /// The chosen sink, or `None` when no flag was given. When built by hand with several
    /// flags set (clap rejects that), `--save` wins over `--spawn` over `--connect`.
    pub fn sink(&self) -> Option<RerunSink> {
        if let Some(path) = &self.save {
            Some(RerunSink::Save(path.clone()))
        } else if self.spawn {
            Some(RerunSink::Spawn)
        } else {
            self.connect.clone().map(RerunSink::Connect)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Debug, Parser)]
    struct Cli {
        #[command(flatten)]
        rerun: RerunArgs,
    }

    fn parse(args: &[&str]) -> Result<RerunArgs, clap::Error> {
        Cli::try_parse_from(std::iter::once("sdh2").chain(args.iter().copied())).map(|c| c.rerun)
    }

    #[test]
    fn flags_choose_one_sink() {
        assert_eq!(parse(&[]).unwrap().sink(), None);
        assert_eq!(
            parse(&["--save", "a.rrd"]).unwrap().sink(),
            Some(RerunSink::Save("a.rrd".into()))
        );
        assert_eq!(parse(&["--spawn"]).unwrap().sink(), Some(RerunSink::Spawn));
        assert_eq!(
            parse(&["--connect"]).unwrap().sink(),
            Some(RerunSink::Connect(DEFAULT_CONNECT_URL.into()))
        );
        assert_eq!(
            parse(&["--connect", "rerun+http://h:1/proxy"])
                .unwrap()
                .sink(),
            Some(RerunSink::Connect("rerun+http://h:1/proxy".into()))
        );
    }

    #[test]
    fn flags_are_mutually_exclusive() {
        assert!(parse(&["--save", "a.rrd", "--spawn"]).is_err());
        assert!(parse(&["--spawn", "--connect"]).is_err());
        assert!(parse(&["--connect", "--save", "a.rrd"]).is_err());
    }
}
