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
use neurogen::page::{PageText, Shown};
use neurogen::run;

const PAGE: &str = include_str!("../../assets/web/page.html");
/// The page's style and script, files of their own (its Content-Security-Policy runs no inline
/// script or style).
const PAGE_FILES: [(&str, &str); 2] = [
    ("page.css", include_str!("../../assets/web/page.css")),
    ("page.js", include_str!("../../assets/web/page.js")),
];
/// Left in every folder `share` writes: `--replace` removes only such a folder, and a share
/// found inside a shared folder is never shared again.
const MARKER: &str = ".neurogen-share";
/// Where the web viewer's files go in the folder.
const VIEWER_DIR: &str = "viewer";
/// The viewer's version: the SDK's, so it reads the recordings the program writes.
const RERUN_VERSION: &str = "0.36.3";

/// Everything the folder gets, known (and every source file checked) before anything is written.
struct Site {
    title: String,
    about: String,
    markdown: String,
    /// Files copied in: from (resolved), and their path in the folder.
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
        let root = dir.canonicalize().ok().filter(|d| d.is_dir()).ok_or_else(|| {
            InputError::flag(
                "DIR",
                format!(
                    "a folder to share (a study's output, a run folder or recordings), not `{}`",
                    dir.display()
                ),
            )
        })?;
        let out = args.out.clone().unwrap_or_else(|| default_out(&dir));
        check_output_dir("--out", &out)?;
        check_out(&dir, &out, args.replace)?;
        let mut gate = Gate { root, out: out.clone(), skip_unsafe: args.skip_unsafe };
        let mut site = if dir.join("report.md").is_file() {
            study_site(&dir, &mut gate)?
        } else if dir.join(run::SETTINGS_FILE).is_file() {
            run_site(&dir, &mut gate)?
        } else {
            recordings_site(&dir, &mut gate)?
        };
        for path in &args.recording {
            match gate.recording(path, "--recording", false)? {
                Some(from) => add_recording(&mut site, from, path),
                None => continue,
            };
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

/// What may go on the public site: regular files inside the shared folder once every link is
/// resolved (or a recording named on the command line), recordings checked whole. Anything else
/// is refused naming it, or left out with a note under `--skip-unsafe`.
struct Gate {
    /// The shared folder, resolved.
    root: PathBuf,
    /// The folder being written: never a source.
    out: PathBuf,
    skip_unsafe: bool,
}

impl Gate {
    /// The resolved regular file `path` names, if it may be published; `anywhere` lets it lie
    /// outside the shared folder (a file the user named).
    fn file(&mut self, path: &Path, what: &str, anywhere: bool) -> Result<Option<PathBuf>, InputError> {
        let resolved = path.canonicalize().map_err(|source| InputError::Read {
            path: path.to_path_buf(),
            hint: format!(" ({what})"),
            source,
        })?;
        let why = if !anywhere && !resolved.starts_with(&self.root) {
            Some(format!("leads out of the shared folder (to {})", resolved.display()))
        } else if !std::fs::metadata(&resolved).is_ok_and(|m| m.is_file()) {
            Some("is not a regular file (a FIFO, a device or a socket)".to_string())
        } else {
            None
        };
        match why {
            None => Ok(Some(resolved)),
            Some(why) => self.refuse(path, &why),
        }
    }

    /// As [`Gate::file`], for a recording: it must also be a whole `.rrd`.
    fn recording(&mut self, path: &Path, what: &str, inside: bool) -> Result<Option<PathBuf>, InputError> {
        if path.extension().is_none_or(|e| e != "rrd") {
            return Err(InputError::flag(what, format!("a .rrd recording, not `{}`", path.display())));
        }
        let Some(resolved) = self.file(path, what, !inside)? else { return Ok(None) };
        match neurogen::log::check_whole_recording(&resolved) {
            Ok(()) => Ok(Some(resolved)),
            Err(why) => self.refuse(path, &why),
        }
    }

    fn refuse(&mut self, path: &Path, why: &str) -> Result<Option<PathBuf>, InputError> {
        if self.skip_unsafe {
            eprintln!("neurogen: share: left out {}: it {why}", path.display());
            return Ok(None);
        }
        Err(InputError::refused(
            path.display().to_string(),
            format!(
                "{why}: share publishes only whole recordings and regular files inside the shared folder; \
                 remove it, or add --skip-unsafe to leave it out"
            ),
        ))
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

/// A study's output: its report, with every file it links copied beside it. A recording it
/// links outside its folder (an absolute `--recordings`) is copied in under `recordings/`, and
/// the page links the copy.
fn study_site(dir: &Path, gate: &mut Gate) -> anyhow::Result<Site> {
    let report = dir.join("report.md");
    let Some(report_file) = gate.file(&report, "the study's report", false)? else {
        anyhow::bail!("{} is left out: nothing to share", report.display());
    };
    let text = neurogen::error::read_text(&report_file)?;
    let title =
        text.lines().find_map(|l| l.strip_prefix("# ")).map_or_else(|| folder_name(dir), str::to_string);
    let mut site = Site {
        title,
        about: "A study run with neurogen: the report (its table and figures) below, and a recording per \
                experiment in Rerun's web viewer here."
            .into(),
        markdown: String::new(),
        files: vec![(report_file, "report.md".into())],
        recordings: Vec::new(),
    };
    if let Some(csv) = gate_existing(gate, &dir.join("report.csv"))? {
        site.files.push((csv, "report.csv".into()));
    }
    let mut markdown = text.lines().filter(|l| !l.starts_with("# ")).collect::<Vec<_>>().join("\n");
    for target in linked_files(&text) {
        let from = if Path::new(&target).is_absolute() { PathBuf::from(&target) } else { dir.join(&target) };
        if std::fs::metadata(&from).is_err() {
            return Err(InputError::refused(
                report.display().to_string(),
                format!("links {target}, which is not there: build the report again (`neurogen report`)"),
            )
            .into());
        }
        if target.ends_with(".rrd") {
            let inside_dir = inside(&target);
            let Some(resolved) = gate.recording(&from, "a recording the report links", inside_dir)? else {
                continue;
            };
            if inside_dir {
                site.recordings.push(Shown { name: stem(&target), path: target.clone() });
                site.files.push((resolved, target));
            } else {
                // The link, and its text where it is the path, name the copy.
                let copy = add_recording(&mut site, resolved, &from);
                let text = super::report::md_text(&target);
                for form in [format!("[{text}]("), format!("]({target})"), format!("](<{target}>)")] {
                    let by = if form.starts_with('[') { format!("[{copy}](") } else { format!("]({copy})") };
                    markdown = markdown.replace(&form, &by);
                }
            }
            continue;
        }
        if !inside(&target) {
            return Err(InputError::refused(
                report.display().to_string(),
                format!("links {target}, outside its folder: only the study's own files are shared"),
            )
            .into());
        }
        if let Some(resolved) = gate.file(&from, "a file the report links", false)? {
            site.files.push((resolved, target));
        }
    }
    // The page's header shows the title.
    site.markdown = markdown;
    Ok(site)
}

/// `path` checked through the gate, if it exists.
fn gate_existing(gate: &mut Gate, path: &Path) -> Result<Option<PathBuf>, InputError> {
    if std::fs::symlink_metadata(path).is_err() {
        return Ok(None);
    }
    gate.file(path, "a file of the shared folder", false)
}

/// The paths a Markdown text links or shows that are files (relative, or absolute paths of this
/// machine), in order, each once; URLs and anchors are left out.
fn linked_files(markdown: &str) -> Vec<String> {
    let mut found: Vec<String> = Vec::new();
    for event in Parser::new_ext(markdown, Options::ENABLE_TABLES) {
        if let Event::Start(Tag::Link { dest_url, .. } | Tag::Image { dest_url, .. }) = event {
            let url = dest_url.to_string();
            let external = url.contains("://") || url.starts_with('#') || url.starts_with("mailto:");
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
/// in it.
fn run_site(dir: &Path, gate: &mut Gate) -> anyhow::Result<Site> {
    let settings = run::settings_of(dir)?;
    let stats_path = dir.join(run::STATS_FILE);
    let stats =
        run::parse_stats(&neurogen::error::read_text(&stats_path)?, &stats_path.display().to_string())?;
    let finished = dir.join(run::RUN_FILE).is_file();
    let mut files = Vec::new();
    for name in [run::SETTINGS_FILE, run::STATS_FILE, run::BEST_FILE, run::RUN_FILE] {
        if let Some(resolved) = gate_existing(gate, &dir.join(name))? {
            files.push((resolved, name.to_string()));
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
    add_found_recordings(&mut site, dir, gate)?;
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
fn recordings_site(dir: &Path, gate: &mut Gate) -> anyhow::Result<Site> {
    let mut site = Site {
        title: format!("Recordings of {}", folder_name(dir)),
        about: "Recordings of neurogen runs, each in Rerun's web viewer.".into(),
        markdown: String::new(),
        files: Vec::new(),
        recordings: Vec::new(),
    };
    add_found_recordings(&mut site, dir, gate)?;
    Ok(site)
}

fn add_found_recordings(site: &mut Site, dir: &Path, gate: &mut Gate) -> Result<(), InputError> {
    for path in rrd_files(dir, &gate.out) {
        if let Some(resolved) = gate.recording(&path, "DIR", true)? {
            add_recording(site, resolved, &path);
        }
    }
    Ok(())
}

/// The `.rrd` entries under `dir` (two levels), sorted. Symlinked folders are not entered, and
/// neither is `skip` (the share being written) or any earlier share (a folder with the marker).
fn rrd_files(dir: &Path, skip: &Path) -> Vec<PathBuf> {
    let skip = skip.canonicalize().ok();
    let mut found = Vec::new();
    let mut folders = vec![(dir.to_path_buf(), 0)];
    while let Some((folder, depth)) = folders.pop() {
        let is_skip = skip.as_ref().is_some_and(|s| folder.canonicalize().is_ok_and(|f| &f == s));
        if is_skip || folder.join(MARKER).exists() {
            continue;
        }
        let Ok(entries) = std::fs::read_dir(&folder) else { continue };
        for entry in entries.flatten() {
            let (path, kind) = (entry.path(), entry.file_type());
            if kind.as_ref().is_ok_and(|k| k.is_dir()) && depth < 2 {
                folders.push((path, depth + 1));
            } else if path.extension().is_some_and(|e| e == "rrd") && !kind.is_ok_and(|k| k.is_dir()) {
                found.push(path);
            }
        }
    }
    found.sort();
    found
}

/// One more recording, under `recordings/` with a name of its own (only letters, digits, `-`,
/// `_` and `.`, so that its path means the same in a URL); returns its path in the folder.
fn add_recording(site: &mut Site, from: PathBuf, named: &Path) -> String {
    let base: String = stem(&named.to_string_lossy())
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') { c } else { '_' })
        .collect();
    let mut name = base.clone();
    let mut n = 2;
    while site.recordings.iter().any(|r| r.name == name) {
        name = format!("{base}-{n}");
        n += 1;
    }
    let target = format!("recordings/{name}.rrd");
    site.files.push((from, target.clone()));
    site.recordings.push(Shown { name, path: target.clone() });
    target
}

/// Writes the folder beside its final place and moves it there whole; returns its size.
fn write_site(c: &Config) -> anyhow::Result<u64> {
    let part = part_folder(&c.out)?;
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

/// A new folder beside `out`, this call's own: `.NAME.PID.N.part`.
fn part_folder(out: &Path) -> anyhow::Result<PathBuf> {
    if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).with_context(|| format!("cannot create {}", parent.display()))?;
    }
    let name = out.file_name().map_or("share".into(), |n| n.to_string_lossy().into_owned());
    for n in 0.. {
        let part = out.with_file_name(format!(".{name}.{}.{n}.part", std::process::id()));
        match std::fs::create_dir(&part) {
            Ok(()) => return Ok(part),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(anyhow::Error::new(e).context(format!("cannot create {}", part.display()))),
        }
    }
    anyhow::bail!("cannot create a folder beside {}", out.display())
}

fn fill(part: &Path, c: &Config) -> anyhow::Result<u64> {
    let mut bytes = 0;
    let viewer = re_web_viewer_server::WebViewerData::load(None)
        .context("this build of neurogen carries no web viewer")?;
    for (file, content) in [
        ("index.html", viewer.index_html()),
        ("re_viewer.js", viewer.viewer_js()),
        ("re_viewer_bg.wasm", viewer.viewer_wasm()),
        ("favicon.ico", viewer.favicon()),
    ] {
        bytes += write_new(part, &format!("{VIEWER_DIR}/{file}"), &mut &content[..])?;
    }
    for (from, to) in &c.site.files {
        let mut source =
            std::fs::File::open(from).with_context(|| format!("cannot read {}", from.display()))?;
        bytes +=
            write_new(part, to, &mut source).with_context(|| format!("cannot copy {}", from.display()))?;
    }
    for (file, content) in PAGE_FILES {
        bytes += write_new(part, file, &mut content.as_bytes())?;
    }
    bytes += write_new(part, "index.html", &mut page(c).as_bytes())?;
    let marker = format!("written by neurogen share from {}\n", folder_name(&c.dir));
    write_new(part, MARKER, &mut marker.as_bytes())?;
    Ok(bytes)
}

/// Streams `from` into the new file `rel` of the folder (created new: never through a link).
fn write_new(part: &Path, rel: &str, from: &mut impl std::io::Read) -> anyhow::Result<u64> {
    let path = part.join(rel);
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).with_context(|| format!("cannot create {}", parent.display()))?;
    }
    let mut file =
        neurogen::output::create_new(&path).with_context(|| format!("cannot write {}", path.display()))?;
    std::io::copy(from, &mut file).with_context(|| format!("cannot write {}", path.display()))
}

/// The page: the template with the site's title, its Markdown as HTML and its recordings, each
/// escaped (`neurogen::page`).
fn page(c: &Config) -> String {
    let text = PageText {
        title: c.site.title.clone(),
        about: c.site.about.clone(),
        source: folder_name(&c.dir),
        rerun_version: RERUN_VERSION.into(),
        markdown: c.site.markdown.clone(),
        recordings: c.site.recordings.clone(),
    };
    neurogen::page::render(PAGE, &text)
}

/// The shared folder's own name: a page for the public says nothing of this machine's paths.
fn folder_name(dir: &Path) -> String {
    let full = dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf());
    full.file_name().map_or_else(|| dir.display().to_string(), |n| n.to_string_lossy().into_owned())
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
