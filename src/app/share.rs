//! `neurogen share DIR`: a folder of static files that any web host serves (GitHub Pages,
//! `python3 -m http.server`, `neurogen serve`): an `index.html` with what DIR holds (a study's
//! report with its table and figures, a run's numbers, or recordings), each recording opened in
//! Rerun's web viewer, which the program carries (the SDK's version: nothing is fetched at run
//! time, no CDN). Every path in it is relative, so the folder works wherever it is put.

use crate::app::Exit;
use std::path::{Component, Path, PathBuf};

use anyhow::Context as _;
use pulldown_cmark::{Event, Options, Parser, Tag};

use crate::cli::ShareArgs;
use crate::error::{InputError, check_output_dir};
use crate::page::{PageText, Shown};
use crate::run;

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
    /// What is copied in, and its path in the folder.
    files: Vec<(Content, String)>,
    recordings: Vec<Shown>,
}

/// A file of the site: one opened (and checked) as it was found, or text made here.
enum Content {
    File(std::fs::File),
    Text(String),
}

/// The most a report.md or a run's settings may hold: they are kilobytes; more is no such file.
const MAX_TEXT_BYTES: u64 = 64 << 20;

struct Config {
    dir: PathBuf,
    out: PathBuf,
    site: Site,
    replace: bool,
}

pub fn run(args: ShareArgs) -> anyhow::Result<Exit> {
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
    Ok(Exit::SUCCESS)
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
        let gate = Gate { root, out: out.clone(), skip_unsafe: args.skip_unsafe };
        // Found in any form (a FIFO, a link out): the gate then says what is wrong with it.
        let there = |name: &str| std::fs::symlink_metadata(dir.join(name)).is_ok();
        let mut site = if there("report.md") {
            study_site(&dir, &gate)?
        } else if there(run::SETTINGS_FILE) {
            run_site(&dir, &gate)?
        } else {
            recordings_site(&dir, &gate)?
        };
        for path in &args.recording {
            if let Some((file, _)) = gate.recording(path, "--recording", false)? {
                add_recording(&mut site, file, path);
            }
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

/// A file that may be published, opened, and where it really is.
type Opened = (std::fs::File, PathBuf);

impl Gate {
    /// The regular file `path` names, opened, and where it really is; or why it may not be
    /// published. `anywhere` lets it lie outside the shared folder (a file the user named). What
    /// is checked is the open file itself, so a path swapped for a link meanwhile is not published.
    fn open(&self, path: &Path, what: &str, anywhere: bool) -> Result<Result<Opened, String>, InputError> {
        let (file, real) = match crate::output::open_regular(path) {
            Ok(opened) => opened,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(InputError::Read {
                    path: path.to_path_buf(),
                    hint: format!(" ({what})"),
                    source: e,
                });
            }
            Err(_) => return Ok(Err("is not a regular file (a FIFO, a device or a socket)".into())),
        };
        if !anywhere && !real.starts_with(&self.root) {
            return Ok(Err(format!("leads out of the shared folder (to {})", real.display())));
        }
        Ok(Ok((file, real)))
    }

    /// [`Gate::open`], a file that may not be published refused or (`--skip-unsafe`) left out.
    fn file(&self, path: &Path, what: &str, anywhere: bool) -> Result<Option<Opened>, InputError> {
        match self.open(path, what, anywhere)? {
            Ok(opened) => Ok(Some(opened)),
            Err(why) => self.refuse(path, &why),
        }
    }

    /// As [`Gate::file`], for a recording: it must also be a whole `.rrd`.
    fn recording(&self, path: &Path, what: &str, inside: bool) -> Result<Option<Opened>, InputError> {
        if path.extension().is_none_or(|e| e != "rrd") {
            return Err(InputError::flag(what, format!("a .rrd recording, not `{}`", path.display())));
        }
        let Some((mut file, real)) = self.file(path, what, !inside)? else { return Ok(None) };
        match crate::log::check_whole_recording_file(&mut file) {
            Ok(()) => Ok(Some((file, real))),
            Err(why) => self.refuse(path, &why),
        }
    }

    /// A file the page is made from (a run's settings, a study's report): checked like any other
    /// but never left out, and read whole (at most `max_bytes`).
    fn needed_text(&self, path: &Path, what: &str, max_bytes: u64) -> Result<String, InputError> {
        use std::io::Read as _;
        let (file, _) = self.open(path, what, false)?.map_err(|why| {
            refusal(
                path,
                &why,
                "the page is made from it, so it cannot be left out: put the file itself in its place",
            )
        })?;
        let io = |source| InputError::Read { path: path.to_path_buf(), hint: format!(" ({what})"), source };
        if file.metadata().map_err(io)?.len() > max_bytes {
            return Err(InputError::refused(
                path.display().to_string(),
                format!("is larger than {} MB: not a file neurogen wrote", max_bytes >> 20),
            ));
        }
        let mut text = String::new();
        file.take(max_bytes).read_to_string(&mut text).map_err(io)?;
        Ok(text)
    }

    fn refuse<T>(&self, path: &Path, why: &str) -> Result<Option<T>, InputError> {
        if self.skip_unsafe {
            eprintln!("neurogen: share: left out {}: it {why}", path.display());
            return Ok(None);
        }
        Err(refusal(path, why, "remove it, or add --skip-unsafe to leave it out"))
    }
}

fn refusal(path: &Path, why: &str, fix: &str) -> InputError {
    InputError::refused(
        path.display().to_string(),
        format!(
            "{why}: share publishes only whole recordings and regular files inside the shared folder; {fix}"
        ),
    )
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
fn study_site(dir: &Path, gate: &Gate) -> anyhow::Result<Site> {
    let report = dir.join("report.md");
    let text = gate.needed_text(&report, "the study's report", MAX_TEXT_BYTES)?;
    let title = text.lines().find_map(|l| l.strip_prefix("# ")).map_or_else(|| folder_name(dir), plain_text);
    let mut site = Site {
        title,
        about: "A study run with neurogen: the report (its table and figures) below, and a recording per \
                experiment in Rerun's web viewer here."
            .into(),
        markdown: String::new(),
        files: Vec::new(),
        recordings: Vec::new(),
    };
    if let Some((csv, _)) = gate_existing(gate, &dir.join("report.csv"))? {
        site.files.push((Content::File(csv), "report.csv".into()));
    }
    let mut markdown = text.clone();
    for target in linked_files(&text) {
        let from = if Path::new(&target).is_absolute() { PathBuf::from(&target) } else { dir.join(&target) };
        if std::fs::symlink_metadata(&from).is_err() {
            return Err(InputError::refused(
                report.display().to_string(),
                format!("links {target}, which is not there: build the report again (`neurogen report`)"),
            )
            .into());
        }
        if target.ends_with(".rrd") {
            let linked = gate.recording(&from, "a recording the report links", inside(&target))?;
            let Some((file, real)) = linked else { continue };
            let path = place_recording(&mut site, file, &real, &gate.root, &from);
            if path != target {
                markdown = relink(&markdown, &target, &path);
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
        if let Some((file, _)) = gate.file(&from, "a file the report links", false)? {
            site.files.push((Content::File(file), target));
        }
    }
    // The published report.md links what the site holds; the page's header shows the title.
    site.files.push((Content::Text(markdown.clone()), "report.md".into()));
    site.markdown = markdown.lines().filter(|l| !l.starts_with("# ")).collect::<Vec<_>>().join("\n");
    Ok(site)
}

/// A recording the report links, at its own place when it lies in the folder (however it was
/// linked, and once), else copied in under `recordings/`; returns its path in the site.
fn place_recording(site: &mut Site, file: std::fs::File, real: &Path, root: &Path, from: &Path) -> String {
    let Some(at) = real.strip_prefix(root).ok().map(|p| p.to_string_lossy().into_owned()) else {
        return add_recording(site, file, from);
    };
    if !site.recordings.iter().any(|r| r.path == at) {
        site.recordings.push(Shown { name: stem(&at), path: at.clone() });
        site.files.push((Content::File(file), at.clone()));
    }
    at
}

/// `markdown` with its links to `target` (and their text, where it is the path) pointing at `to`.
fn relink(markdown: &str, target: &str, to: &str) -> String {
    let text = super::report::md_text(target);
    let mut out = markdown.replace(&format!("[{text}]("), &format!("[{to}]("));
    for form in [format!("]({target})"), format!("](<{target}>)")] {
        out = out.replace(&form, &format!("]({to})"));
    }
    out
}

/// A line of Markdown as the text it shows (a title's escapes and emphasis gone).
fn plain_text(markdown: &str) -> String {
    Parser::new(markdown)
        .filter_map(|e| match e {
            Event::Text(t) | Event::Code(t) | Event::Html(t) | Event::InlineHtml(t) => Some(t.into_string()),
            _ => None,
        })
        .collect()
}

/// `path` checked through the gate, if it exists.
fn gate_existing(gate: &Gate, path: &Path) -> Result<Option<(std::fs::File, PathBuf)>, InputError> {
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
fn run_site(dir: &Path, gate: &Gate) -> anyhow::Result<Site> {
    // Read through the gate: a run's file that leads out is never read, let alone published.
    let settings_path = dir.join(run::SETTINGS_FILE);
    let origin = crate::error::Origin::from(settings_path.as_path());
    let settings_text = gate.needed_text(&settings_path, "the run's settings", MAX_TEXT_BYTES)?;
    let layer = crate::spec::Settings::parse_layer(&settings_text, &origin)?;
    let settings = crate::spec::Settings::from_layers(&[(origin, layer)])?;
    let stats_path = dir.join(run::STATS_FILE);
    let stats_text = gate.needed_text(&stats_path, "the run's statistics", u64::MAX)?;
    let stats = run::parse_stats(&stats_text, &stats_path.display().to_string())?;
    let finished = dir.join(run::RUN_FILE).is_file();
    let mut files = vec![
        (Content::Text(settings_text), run::SETTINGS_FILE.to_string()),
        (Content::Text(stats_text), run::STATS_FILE.to_string()),
    ];
    for name in [run::BEST_FILE, run::RUN_FILE] {
        if let Some((file, _)) = gate_existing(gate, &dir.join(name))? {
            files.push((Content::File(file), name.to_string()));
        }
    }
    let links: Vec<String> = files.iter().map(|(_, n)| format!("[{n}]({n})")).collect();
    // `evolve`'s figure of the run's fitness, when the run has one: shown, and its SVG published.
    let mut figure = String::new();
    for name in run::FITNESS_FIGURE_FILES {
        if let Some((file, _)) = gate_existing(gate, &dir.join(name))? {
            files.push((Content::File(file), name.to_string()));
        }
    }
    if files.iter().any(|(_, n)| n == run::FITNESS_FIGURE_FILES[1]) {
        figure = format!("![fitness per generation]({})\n\n", run::FITNESS_FIGURE_FILES[1]);
    }
    let mut markdown = format!(
        "{} generations of {} (seed {}){}. Files: {}.\n\n{figure}| generation | best | mean | worst |\n|---|---|---|---|\n",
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
fn recordings_site(dir: &Path, gate: &Gate) -> anyhow::Result<Site> {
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

fn add_found_recordings(site: &mut Site, dir: &Path, gate: &Gate) -> Result<(), InputError> {
    for path in rrd_files(dir, &gate.out) {
        if let Some((file, _)) = gate.recording(&path, "DIR", true)? {
            add_recording(site, file, &path);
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
fn add_recording(site: &mut Site, from: std::fs::File, named: &Path) -> String {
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
    site.files.push((Content::File(from), target.clone()));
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
    for (content, to) in &c.site.files {
        bytes += match content {
            // From the start: a recording's check read its end.
            Content::File(file) => {
                let mut from = file;
                std::io::Seek::rewind(&mut from)
                    .map_err(anyhow::Error::new)
                    .and_then(|()| write_new(part, to, &mut from))
            }
            Content::Text(text) => write_new(part, to, &mut text.as_bytes()),
        }
        .with_context(|| format!("cannot copy {to}"))?;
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
        crate::output::create_new(&path).with_context(|| format!("cannot write {}", path.display()))?;
    std::io::copy(from, &mut file).with_context(|| format!("cannot write {}", path.display()))
}

/// The page: the template with the site's title, its Markdown as HTML and its recordings, each
/// escaped (`crate::page`).
fn page(c: &Config) -> String {
    let text = PageText {
        title: c.site.title.clone(),
        about: c.site.about.clone(),
        source: folder_name(&c.dir),
        rerun_version: RERUN_VERSION.into(),
        markdown: c.site.markdown.clone(),
        recordings: c.site.recordings.clone(),
    };
    crate::page::render(PAGE, &text)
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
