//! `neurogen tables`: fit the sensor model to real tables and write the default tables.

use crate::app::Exit;
use std::time::Instant;

use anyhow::Context as _;

use crate::cli::TablesCommand;
use crate::error::InputError;
use crate::run;
use crate::sensors::{KindModel, SamTable, SensorModel};

pub fn run(command: TablesCommand) -> anyhow::Result<Exit> {
    match command {
        TablesCommand::Fit { real, out } => {
            crate::error::check_output_dir("--out", &out)?;
            let load = |name: &str| -> Result<SamTable, InputError> {
                let path = real.join(format!("{name}.sam"));
                let text = crate::error::read_text(&path)?;
                let t = SamTable::parse(&text, &path.display().to_string())?;
                for w in &t.warnings {
                    eprintln!("neurogen: warning: {w}");
                }
                if t.nsensors != crate::spec::NUM_SENSORS {
                    return Err(InputError::Line {
                        file: path.as_path().into(),
                        line: 1,
                        message: format!("{} sensors: expected 8", t.nsensors),
                    });
                }
                Ok(t)
            };
            let names = ["wall", "round", "small", "light"];
            let real_tables = names.map(load);
            let mut fitted = Vec::new();
            for (name, table) in names.iter().zip(real_tables) {
                let table = table?;
                let started = Instant::now();
                let model = KindModel::fit(&table);
                let err = model.rms_error(&table);
                println!(
                    "{name:>5}: rms error {err:6.1} of 1023 ({:.1} %), decay {:.2} mm, shape {:.2}, lobe {:.1} deg, offset {:.3}, ceiling {:.3} ({:.1} s)",
                    100.0 * err / 1023.0,
                    model.decay_mm,
                    model.shape,
                    model.lobe_deg,
                    model.offset,
                    model.ceiling,
                    started.elapsed().as_secs_f64()
                );
                fitted.push(model);
            }
            let [wall, round, small, light]: [KindModel; 4] =
                fitted.try_into().map_err(|_| anyhow::anyhow!("four models expected"))?;
            let model = SensorModel { wall, round, small, light };
            std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
            let header = "# The analytic sensor model fitted to real Khepera tables by `neurogen tables fit`;\n\
                          # the .sam files beside it are what it predicts. See docs/model.md.\n";
            run::write_atomic(
                &out.join("model.toml"),
                (header.to_string() + &toml::to_string(&model)?).as_bytes(),
            )?;
            for (name, m) in names.iter().zip([&model.wall, &model.round, &model.small, &model.light]) {
                run::write_atomic(&out.join(format!("{name}.sam")), m.to_table().to_sam_string().as_bytes())?;
            }
            println!(
                "wrote model.toml and {} to {}",
                names.map(|n| format!("{n}.sam")).join(", "),
                out.display()
            );
            Ok(Exit::SUCCESS)
        }
    }
}
