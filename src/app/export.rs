//! `neurogen export`: a genome's controller as C and ONNX for a robot (each task's
//! [`crate::task::Task::export`]), from a genome file or a run's champion, under the settings it
//! was evolved with.

use std::path::PathBuf;

use crate::app::Exit;
use crate::brain::Genome;
use crate::cli::ExportArgs;
use crate::error::{InputError, check_output_dir, check_output_file};
use crate::run::write_atomic;
use crate::spec::Settings;

const FILES: [&str; 3] = ["neurogen_controller.h", "neurogen_controller.c", "neurogen_controller.onnx"];

pub fn run(args: ExportArgs) -> anyhow::Result<Exit> {
    let (settings, genome, source, settings_origin) = chosen(&args)?;
    let task = crate::task::build(settings)?;
    // A setting the export refuses is named in the file it came from.
    let exported = task.export(&genome, &source).map_err(|e| match e {
        InputError::Field { field, expected, .. } => {
            InputError::Field { file: settings_origin.as_str().into(), field, expected }
        }
        other => other,
    })?;
    check_output_dir("--out", &args.out)?;
    for f in FILES {
        check_output_file("--out", &args.out.join(f))?;
    }
    std::fs::create_dir_all(&args.out)?;
    write_atomic(&args.out.join(FILES[0]), exported.header.as_bytes())?;
    write_atomic(&args.out.join(FILES[1]), exported.source.as_bytes())?;
    write_atomic(&args.out.join(FILES[2]), &exported.onnx)?;
    println!("{} in {}", FILES.join(", "), args.out.display());
    Ok(Exit::SUCCESS)
}

/// The genome `--genome` or `--run` names, its settings, where it came from in words, and where
/// its settings came from.
fn chosen(args: &ExportArgs) -> Result<(Settings, Genome, String, String), InputError> {
    match (&args.genome, &args.run) {
        (Some(path), None) => {
            let (settings, genome, folder) =
                super::setup::genome_with_settings(path, args.config.as_deref())?;
            let settings_origin = match (folder, &args.config) {
                (Some(dir), _) => dir.join(crate::run::SETTINGS_FILE).display().to_string(),
                (None, Some(config)) => config.display().to_string(),
                (None, None) => "the built-in settings".to_string(),
            };
            Ok((settings, genome, path.display().to_string(), settings_origin))
        }
        (None, Some(dir)) => {
            if args.config.is_some() {
                return Err(InputError::flag(
                    "--config",
                    "no --config with --run: a run is exported under its own settings",
                ));
            }
            let (settings, genome) = super::trial::run_best(dir)?;
            let best: PathBuf = dir.join(crate::run::BEST_FILE);
            let settings_origin = dir.join(crate::run::SETTINGS_FILE).display().to_string();
            Ok((settings, genome, best.display().to_string(), settings_origin))
        }
        _ => Err(InputError::flag("--genome, --run", "one of them: the genome to export")),
    }
}
