//! `neurogen share DIR`: a folder of static files that any web host serves (GitHub Pages,
//! `python3 -m http.server`, `neurogen serve`): an `index.html` with what DIR holds (a study's
//! report with its table and figures, a run's numbers, or recordings), each recording opened in
//! Rerun's web viewer, which the program carries (the SDK's version: nothing is fetched at run
//! time, no CDN). Every path in it is relative, so the folder works wherever it is put.

use std::path::{Component, Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context as _;
use pulldown_cmark::{Event, Options, Parser, Tag};

use crate::cli::ShareArgs;
use neurogen::error::{InputError, check_output_dir};
use neurogen::run;

const PAGE: &str = include_str!("../../assets/web/page.html");
/// Left in every folder `share` writes: `--replace` removes only such a folder.
const MARKER: &str = ".neurogen-share";
/// Where the web viewer's files go in the folder.
const VIEWER_DIR: &str = "viewer";
/// The viewer's version: the SDK's, so it reads the recordings the program writes.
const RERUN_VERSION: &str = "0.36.3";

/// A recording on the page: its button's name and its path in the folder.
#[derive(serde::Serialize)]
struct Shown {
    name: String,
    path: String,
}

/// Everything the folder gets, known (and every source file found) before anything is written.
struct Site {
    title: String,
    about: String,
    markdown: String,
    /// Files copied in: from, and their path in the folder.
    files: Vec<(PathBuf, String)>,
    recordings: Vec<Shown>,
}

struct Config {
    dir: PathBuf,
    out: PathBuf,
    site: Site,
    replace: bool,
}

pub fn run(args: ShareArgs) -> anyhow::Result<ExitCode> {
    let c = Config::from_args(&args)?;
    let bytes = write_site(&c)?;
    let n = c.site.recordings.len();
    eprintln!(
        "shared {} in {} ({n} recording{}, {:.1} MB with the viewer): open it through a web server, e.g. \
         `neurogen serve {}` (a file:// page cannot load the viewer)",
        c.dir.display(),
        c.out.display(),
        if n == 1 { "" } else { "s" },
        bytes as f64 / 1e6,
        c.out.display()
    );
    Ok(ExitCode::SUCCESS)
}

impl Config {
    fn from_args(args: &ShareArgs) -> anyhow::Result<Config> {
        let dir = args.dir.clone();
        if !dir.is_dir() {
            return Err(InputError::flag(
                "DIR",
                format!(
                    "a folder to share (a study's output, a run folder or recordings), not `{}`",
                    dir.display()
                ),
            )
            .into());
        }
        let out = args.out.clone().unwrap_or_else(|| default_out(&dir));
        check_output_dir("--out", &out)?;
        check_out(&dir, &out, args.replace)?;
        let mut site = if dir.join("report.md").is_file() {
            study_site(&dir)?
        } else if dir.join(run::SETTINGS_FILE).is_file() {
            run_site(&dir, &out)?
        } else {
            recordings_site(&dir, &out)?
        };
        for path in &args.recording {
            add_recording(&mut site, path, "--recording")?;
        }
        if site.recordings.is_empty() && site.markdown.is_empty() {
            return Err(InputError::refused(
                dir.display().to_string(),
                "has no report.md, no run (settings.toml) and no .rrd recording: nothing to share",
            )
            .into());
        }
        Ok(Config { dir, out, site, replace: args.replace })
    }
}

/// `DIR-web` beside DIR (for `.`, beside the folder it is).
fn default_out(dir: &Path) -> PathBuf {
    let beside =
        if dir.file_name().is_some() { dir.to_path_buf() } else { dir.canonicalize().unwrap_or_default() };
    beside.with_file_name(format!("{}-web", folder_name(dir)))
}

/// The output may be a new or empty folder, or one `share` wrote (with --replace); never DIR
/// itself or a folder that holds it.
fn check_out(dir: &Path, out: &Path, replace: bool) -> Result<(), InputError> {
    let flag = |expected: &str| InputError::flag("--out", expected);
    if let (Ok(d), Ok(o)) = (dir.canonicalize(), out.canonicalize())
        && d.starts_with(&o)
    {
        return Err(flag(&format!("a folder apart from DIR, not `{}`, which holds it", out.display())));
    }
    let Ok(mut entries) = std::fs::read_dir(out) else { return Ok(()) };
    if entries.next().is_none() {
        return Ok(());
    }
    match (out.join(MARKER).is_file(), replace) {
        (true, true) => Ok(()),
        (true, false) => Err(flag(&format!(
            "a new folder: `{}` is an earlier share; add --replace to write it again",
            out.display()
        ))),
        (false, _) => Err(flag(&format!(
            "a new or empty folder: `{}` holds files `share` did not write, which it never replaces",
            out.display()
        ))),
    }
}

/// A study's output: its report, with every file it links copied beside it.
fn study_site(dir: &Path) -> anyhow::Result<Site> {
    let report = dir.join("report.md");
    let text = neurogen::error::read_text(&report)?;
    let title = text
        .lines()
        .find_map(|l| l.strip_prefix("# "))
        .map_or_else(|| dir.display().to_string(), str::to_string);
    let mut site = Site {
        title,
        about: "A study run with neurogen: the report (its table and figures) below, and a recording per \
                experiment in Rerun's web viewer here."
            .into(),
        markdown: String::new(),
        files: vec![(report.clone(), "report.md".into())],
        recordings: Vec::new(),
    };
    if dir.join("report.csv").is_file() {
        site.files.push((dir.join("report.csv"), "report.csv".into()));
    }
    for target in linked_files(&text) {
        let from = dir.join(&target);
        if !from.is_file() {
            return Err(InputError::refused(
                report.display().to_string(),
                format!("links {target}, which is not there: build the report again (`neurogen report`)"),
            )
            .into());
        }
        if !inside(&target) {
            return Err(InputError::refused(
                report.display().to_string(),
                format!("links {target}, outside its folder: share a study whose recordings are under it"),
            )
            .into());
        }
        if target.ends_with(".rrd") {
            site.recordings.push(Shown { name: stem(&target), path: target.clone() });
        }
        site.files.push((from, target));
    }
    // The page's header shows the title.
    site.markdown = text.lines().filter(|l| !l.starts_with("# ")).collect::<Vec<_>>().join("\n");
    Ok(site)
}

/// The relative paths a Markdown text links or shows, in order, each once.
fn linked_files(markdown: &str) -> Vec<String> {
    let mut found: Vec<String> = Vec::new();
    for event in Parser::new_ext(markdown, Options::ENABLE_TABLES) {
        if let Event::Start(Tag::Link { dest_url, .. } | Tag::Image { dest_url, .. }) = event {
            let url = dest_url.to_string();
            let external = url.contains("://") || url.starts_with('#') || url.starts_with('/');
            if !external && !url.is_empty() && !found.contains(&url) {
                found.push(url);
            }
        }
    }
    found
}

/// A relative path that stays in its folder (no `..`, not absolute).
fn inside(path: &str) -> bool {
    Path::new(path).components().all(|c| matches!(c, Component::Normal(_) | Component::CurDir))
}

fn stem(path: &str) -> String {
    Path::new(path).file_stem().map_or(path.into(), |s| s.to_string_lossy().into_owned())
}

/// A run folder: its settings, its curve as a table, its files to download, and any recording
/// in it (none of an earlier share's, at `out`).
fn run_site(dir: &Path, out: &Path) -> anyhow::Result<Site> {
    let settings = run::settings_of(dir)?;
    let stats_path = dir.join(run::STATS_FILE);
    let stats =
        run::parse_stats(&neurogen::error::read_text(&stats_path)?, &stats_path.display().to_string())?;
    let finished = dir.join(run::RUN_FILE).is_file();
    let mut files = Vec::new();
    for name in [run::SETTINGS_FILE, run::STATS_FILE, run::BEST_FILE, run::RUN_FILE] {
        if dir.join(name).is_file() {
            files.push((dir.join(name), name.to_string()));
        }
    }
    let links: Vec<String> = files.iter().map(|(_, n)| format!("[{n}]({n})")).collect();
    let mut markdown = format!(
        "{} generations of {} (seed {}){}. Files: {}.\n\n| generation | best | mean | worst |\n|---|---|---|---|\n",
        settings.ga.generations,
        settings.ga.population,
        settings.seed,
        if finished { "" } else { "; **not finished**: the table stops where the run is" },
        links.join(" · ")
    );
    let step = (stats.len() / 10).max(1);
    for (i, g) in stats.iter().enumerate() {
        if i % step == 0 || i + 1 == stats.len() {
            markdown.push_str(&format!(
                "| {} | {:.4} | {:.4} | {:.4} |\n",
                g.generation, g.best, g.mean, g.worst
            ));
        }
    }
    let mut site = Site {
        title: format!("Run {}", settings.name),
        about: "A run of neurogen: its fitness by generation and its files below, its recordings in Rerun's \
                web viewer here."
            .into(),
        markdown,
        files,
        recordings: Vec::new(),
    };
    for path in rrd_files(dir, out) {
        add_recording(&mut site, &path, "DIR")?;
    }
    if site.recordings.is_empty() {
        eprintln!(
            "neurogen: {} holds no recording (evolve writes recordings/NAME.rrd by default): add one with \
             --recording FILE.rrd",
            dir.display()
        );
    }
    Ok(site)
}

/// A folder of recordings, found down to two levels (a study's `recordings/`, a run's).
fn recordings_site(dir: &Path, out: &Path) -> anyhow::Result<Site> {
    let mut site = Site {
        title: format!("Recordings of {}", folder_name(dir)),
        about: "Recordings of neurogen runs, each in Rerun's web viewer.".into(),
        markdown: String::new(),
        files: Vec::new(),
        recordings: Vec::new(),
    };
    for path in rrd_files(dir, out) {
        add_recording(&mut site, &path, "DIR")?;
    }
    Ok(site)
}

/// The `.rrd` files under `dir` (two levels), sorted; none under `skip` (an earlier share).
fn rrd_files(dir: &Path, skip: &Path) -> Vec<PathBuf> {
    let skip = skip.canonicalize().ok();
    let mut found = Vec::new();
    let mut folders = vec![(dir.to_path_buf(), 0)];
    while let Some((folder, depth)) = folders.pop() {
        if skip.as_ref().is_some_and(|s| folder.canonicalize().is_ok_and(|f| &f == s)) {
            continue;
        }
        let Ok(entries) = std::fs::read_dir(&folder) else { continue };
        for path in entries.flatten().map(|e| e.path()) {
            if path.is_dir() && depth < 2 {
                folders.push((path, depth + 1));
            } else if path.extension().is_some_and(|e| e == "rrd") && path.is_file() {
                found.push(path);
            }
        }
    }
    found.sort();
    found
}

/// One more recording, under `recordings/` with a name of its own.
fn add_recording(site: &mut Site, path: &Path, flag: &str) -> Result<(), InputError> {
    if path.extension().is_none_or(|e| e != "rrd") || !path.is_file() {
        return Err(InputError::flag(flag, format!("a .rrd recording, not `{}`", path.display())));
    }
    let base = stem(&path.to_string_lossy());
    let mut name = base.clone();
    let mut n = 2;
    while site.recordings.iter().any(|r| r.name == name) {
        name = format!("{base}-{n}");
        n += 1;
    }
    let target = format!("recordings/{name}.rrd");
    site.files.push((path.to_path_buf(), target.clone()));
    site.recordings.push(Shown { name, path: target });
    Ok(())
}

/// Writes the folder beside its final place and moves it there whole; returns its size.
fn write_site(c: &Config) -> anyhow::Result<u64> {
    let name = c.out.file_name().map_or("share".into(), |n| n.to_string_lossy().into_owned());
    let part = c.out.with_file_name(format!(".{name}.part{}", std::process::id()));
    let written = fill(&part, c);
    let moved = written.and_then(|bytes| {
        if c.replace && c.out.exists() {
            std::fs::remove_dir_all(&c.out).with_context(|| format!("cannot replace {}", c.out.display()))?;
        } else if c.out.is_dir() {
            std::fs::remove_dir(&c.out).with_context(|| format!("cannot replace {}", c.out.display()))?;
        }
        std::fs::rename(&part, &c.out)
            .with_context(|| format!("cannot move {} to {}", part.display(), c.out.display()))?;
        Ok(bytes)
    });
    if moved.is_err() {
        let _ = std::fs::remove_dir_all(&part);
    }
    moved
}

fn fill(part: &Path, c: &Config) -> anyhow::Result<u64> {
    let write = |rel: &str, bytes: &[u8]| -> anyhow::Result<u64> {
        let path = part.join(rel);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).with_context(|| format!("cannot create {}", parent.display()))?;
        }
        std::fs::write(&path, bytes).with_context(|| format!("cannot write {}", path.display()))?;
        Ok(bytes.len() as u64)
    };
    let mut bytes = 0;
    let viewer = re_web_viewer_server::WebViewerData::load(None)
        .context("this build of neurogen carries no web viewer")?;
    for (file, content) in [
        ("index.html", viewer.index_html()),
        ("re_viewer.js", viewer.viewer_js()),
        ("re_viewer_bg.wasm", viewer.viewer_wasm()),
        ("favicon.ico", viewer.favicon()),
    ] {
        bytes += write(&format!("{VIEWER_DIR}/{file}"), content)?;
    }
    for (from, to) in &c.site.files {
        let content = std::fs::read(from).with_context(|| format!("cannot read {}", from.display()))?;
        bytes += write(to, &content)?;
    }
    bytes += write("index.html", page(c)?.as_bytes())?;
    write(MARKER, format!("written by neurogen share from {}\n", folder_name(&c.dir)).as_bytes())?;
    Ok(bytes)
}

/// The page: the template with the site's title, its Markdown as HTML and its recordings.
fn page(c: &Config) -> anyhow::Result<String> {
    let mut body = String::new();
    pulldown_cmark::html::push_html(&mut body, Parser::new_ext(&c.site.markdown, Options::ENABLE_TABLES));
    let recordings = serde_json::to_string(&c.site.recordings)?.replace("</", "<\\/");
    Ok(PAGE
        .replace("{{title}}", &escape(&c.site.title))
        .replace("{{about}}", &escape(&c.site.about))
        .replace("{{rerun_version}}", RERUN_VERSION)
        .replace("{{source}}", &escape(&folder_name(&c.dir)))
        .replace("{{recordings}}", &recordings)
        .replace("{{body}}", &body))
}

/// The shared folder's own name: a page for the public says nothing of this machine's paths.
fn folder_name(dir: &Path) -> String {
    let full = dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf());
    full.file_name().map_or_else(|| dir.display().to_string(), |n| n.to_string_lossy().into_owned())
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::{inside, linked_files};

    #[test]
    fn a_report_links_its_figures_and_recordings_once() {
        let md = "![a](figures/a.png) [r](recordings/x.rrd) [r again](recordings/x.rrd) [web](https://x.org/y) [top](#t)";
        assert_eq!(linked_files(md), ["figures/a.png", "recordings/x.rrd"]);
    }

    #[test]
    fn links_out_of_the_folder_are_told_apart() {
        assert!(inside("figures/a.png") && inside("./a.rrd"));
        assert!(!inside("../x.rrd") && !inside("/tmp/x.rrd") && !inside("a/../../b"));
    }
}
