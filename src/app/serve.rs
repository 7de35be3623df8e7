//! `neurogen serve DIR`: a folder `share` wrote, served on localhost for a quick look. A static
//! server with the types a browser needs (the viewer's `.wasm` as `application/wasm`), nothing
//! outside the folder, until Ctrl-C.

use std::path::{Component, Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::Ordering;
use std::time::Duration;

use crate::cli::ServeArgs;
use neurogen::error::InputError;

pub fn run(args: ServeArgs) -> anyhow::Result<ExitCode> {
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
    let server = tiny_http::Server::http(("127.0.0.1", args.port)).map_err(|e| {
        InputError::flag(
            "--port",
            format!("a free port on 127.0.0.1 ({}: {e}); choose another with --port N", args.port),
        )
    })?;
    super::setup::serving();
    eprintln!("serving {} at http://localhost:{}/ : Ctrl-C to stop", args.dir.display(), args.port);
    while !neurogen::run::INTERRUPTED.load(Ordering::SeqCst) {
        match server.recv_timeout(Duration::from_millis(200)) {
            Ok(Some(request)) => answer(&root, request),
            Ok(None) => {}
            Err(e) => eprintln!("neurogen: serve: {e}"),
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// One request: the file under `root` it names (a folder's index.html), or 404.
fn answer(root: &Path, request: tiny_http::Request) {
    let file = file_for(root, request.url());
    let response = match file.as_deref().map(std::fs::File::open) {
        Some(Ok(f)) => {
            let kind = content_type(file.as_deref().unwrap_or(root));
            let header = tiny_http::Header::from_bytes(&b"Content-Type"[..], kind.as_bytes());
            let mut response = tiny_http::Response::from_file(f).boxed();
            if let Ok(h) = header {
                response.add_header(h);
            }
            response
        }
        _ => tiny_http::Response::from_string("not found").with_status_code(404).boxed(),
    };
    if let Err(e) = request.respond(response) {
        // A browser that went away mid-file is not the server's trouble.
        if e.kind() != std::io::ErrorKind::BrokenPipe && e.kind() != std::io::ErrorKind::ConnectionReset {
            eprintln!("neurogen: serve: {e}");
        }
    }
}

/// The file a URL names under `root`: its path without query, percent-decoded, with no `..`
/// and no link that leads out of `root`.
fn file_for(root: &Path, url: &str) -> Option<PathBuf> {
    let path = url.split(['?', '#']).next().unwrap_or("");
    let decoded = percent_decode(path)?;
    let relative = Path::new(decoded.trim_start_matches('/'));
    if !relative.components().all(|c| matches!(c, Component::Normal(_) | Component::CurDir)) {
        return None;
    }
    let mut full = root.join(relative);
    if full.is_dir() {
        full = full.join("index.html");
    }
    let real = full.canonicalize().ok()?;
    (real.starts_with(root) && real.is_file()).then_some(real)
}

fn percent_decode(text: &str) -> Option<String> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

fn content_type(path: &Path) -> &'static str {
    match path.extension().and_then(|e| e.to_str()).unwrap_or("") {
        "html" => "text/html; charset=utf-8",
        "js" => "text/javascript",
        "wasm" => "application/wasm",
        "css" => "text/css",
        "svg" => "image/svg+xml",
        "png" => "image/png",
        "ico" => "image/x-icon",
        "json" => "application/json",
        "md" | "csv" | "toml" => "text/plain; charset=utf-8",
        _ => "application/octet-stream",
    }
}

#[cfg(test)]
mod tests {
    use super::file_for;

    /// Files under the root are served; `..`, encoded or not, and missing files are not.
    #[test]
    fn only_files_under_the_root_are_served() {
        let root = std::env::temp_dir().join(format!("neurogen-serve-test-{}", std::process::id()));
        std::fs::create_dir_all(root.join("viewer")).unwrap();
        std::fs::write(root.join("index.html"), "x").unwrap();
        std::fs::write(root.join("viewer/index.html"), "y").unwrap();
        let root = root.canonicalize().unwrap();
        assert_eq!(file_for(&root, "/"), Some(root.join("index.html")));
        assert_eq!(file_for(&root, "/viewer/?url=x"), Some(root.join("viewer/index.html")));
        assert_eq!(file_for(&root, "/viewer%2Findex.html"), Some(root.join("viewer/index.html")));
        for bad in ["/../etc/passwd", "/%2e%2e/etc/passwd", "/viewer/../../x", "/missing.html", "/%zz"] {
            assert_eq!(file_for(&root, bad), None, "{bad}");
        }
        std::fs::remove_dir_all(&root).unwrap();
    }
}
