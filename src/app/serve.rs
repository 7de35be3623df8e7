//! `neurogen serve DIR`: a folder `share` wrote, served on localhost for a quick look, by the
//! library's static server ([`crate::log::http`]: the types a browser needs, nothing outside
//! the folder, GET and HEAD from this machine only), until Ctrl-C.

use crate::app::Exit;

use crate::cli::ServeArgs;
use crate::error::InputError;
use crate::log::http::{self, Files, StaticServer};

pub fn run(args: ServeArgs) -> anyhow::Result<Exit> {
    let root = args.dir.canonicalize().ok().filter(|d| d.join("index.html").is_file()).ok_or_else(|| {
        InputError::flag(
            "DIR",
            format!(
                "a folder with an index.html (`neurogen share SOURCE --out {}` writes one), not `{}`",
                args.dir.display(),
                args.dir.display()
            ),
        )
    })?;
    let listener = http::bind(args.port).map_err(|e| {
        InputError::flag(
            "--port",
            format!("a free port on 127.0.0.1 ({}: {e}); choose another with --port N", args.port),
        )
    })?;
    let _server = StaticServer::start(listener, Files::Folder(root), "serve-http")?;
    super::setup::serving();
    eprintln!("serving {} at http://localhost:{}/ : Ctrl-C to stop", args.dir.display(), args.port);
    super::setup::until_interrupted();
    Ok(Exit::SUCCESS)
}
