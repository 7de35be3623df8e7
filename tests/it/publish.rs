//! Publishing that holds against hostile files and text: `share` puts on the site only regular
//! files of the shared folder and whole recordings, every title is text on the page, no writer
//! follows a link, two writers of one recording never share a file, a full disk leaves nothing
//! half-written, and report.md links its recordings from its own folder.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use crate::common::{neurogen, temp_dir};

fn run(cmd: &mut Command) -> Output {
    cmd.output().unwrap()
}

fn ok(out: &Output) -> String {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Exit code 2 and a message holding every `expect`.
fn refused(out: &Output, expect: &[&str]) -> String {
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{err}");
    for e in expect {
        assert!(err.contains(e), "`{e}` not in: {err}");
    }
    err
}

/// A small finished run with its recording inside its folder.
fn run_folder(dir: &Path) -> PathBuf {
    let run_dir = dir.join("run");
    ok(&run(neurogen()
        .args(["evolve", "--generations", "2", "--population", "10", "--out"])
        .arg(&run_dir)
        .arg("--save")
        .arg(run_dir.join("rec.rrd"))));
    run_dir
}

/// Every file under `dir`, as (relative path, bytes).
fn site_files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().display().to_string();
                out.push((rel, std::fs::read(&p).unwrap()));
            }
        }
    }
    out
}

#[cfg(unix)]
#[test]
fn share_publishes_only_regular_files_of_the_folder_and_whole_recordings() {
    use std::os::unix::fs::symlink;
    let dir = temp_dir("publish-links");
    let run_dir = run_folder(&dir);
    let secret = dir.join("secret");
    std::fs::create_dir_all(secret.join("more")).unwrap();
    std::fs::write(secret.join("key.txt"), "TOP-SECRET-KEY").unwrap();
    std::fs::copy(run_dir.join("rec.rrd"), secret.join("more/elsewhere.rrd")).unwrap();
    let share = |out: &str, extra: &[&str]| {
        run(neurogen().arg("share").arg(&run_dir).arg("--out").arg(dir.join(out)).args(extra))
    };

    // best.json a link out of the folder: refused by name, nothing written.
    let best = run_dir.join("best.json");
    std::fs::rename(&best, dir.join("best.json.kept")).unwrap();
    symlink(secret.join("key.txt"), &best).unwrap();
    refused(&share("site", &[]), &["best.json", "leads out of the shared folder", "--skip-unsafe"]);
    assert!(!dir.join("site").exists());
    std::fs::remove_file(&best).unwrap();
    std::fs::rename(dir.join("best.json.kept"), &best).unwrap();

    // A file named .rrd that is no recording, and a recording cut short.
    std::fs::write(run_dir.join("notes.rrd"), "TOP-SECRET-KEY").unwrap();
    refused(&share("site", &[]), &["notes.rrd", "not a Rerun recording"]);
    std::fs::remove_file(run_dir.join("notes.rrd")).unwrap();
    let whole = std::fs::read(run_dir.join("rec.rrd")).unwrap();
    std::fs::write(run_dir.join("cut.rrd"), &whole[..whole.len() - 10]).unwrap();
    refused(&share("site", &[]), &["cut.rrd", "not whole"]);
    std::fs::remove_file(run_dir.join("cut.rrd")).unwrap();

    // A FIFO named .rrd is refused without being opened (the share does not hang).
    let fifo = run_dir.join("pipe.rrd");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    refused(&share("site", &[]), &["pipe.rrd", "not a regular file"]);
    std::fs::remove_file(&fifo).unwrap();

    // A linked folder that leads out, a linked recording out, and an earlier share inside.
    symlink(secret.join("more"), run_dir.join("linked")).unwrap();
    symlink(secret.join("more/elsewhere.rrd"), run_dir.join("link.rrd")).unwrap();
    ok(&share("first", &["--skip-unsafe"]));
    std::fs::rename(dir.join("first"), run_dir.join("old-share")).unwrap();
    refused(&share("site", &[]), &["link.rrd", "leads out"]);
    let said = ok(&share("site", &["--skip-unsafe"]));
    assert!(said.contains("left out") && said.contains("link.rrd"), "{said}");
    let files = site_files(&dir.join("site"));
    let recordings: Vec<&String> = files.iter().map(|(n, _)| n).filter(|n| n.ends_with(".rrd")).collect();
    assert_eq!(recordings, [&"recordings/rec.rrd".to_string()], "only the run's own recording");
    let published = &files.iter().find(|(n, _)| n == "recordings/rec.rrd").unwrap().1;
    assert!(*published == whole, "the recording published whole, byte for byte");
    assert!(files.iter().all(|(_, b)| !String::from_utf8_lossy(b).contains("TOP-SECRET-KEY")));
    assert!(
        files.iter().all(|(n, _)| !n.contains("old-share") && !n.contains("elsewhere")),
        "{:?}",
        files.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
}

/// `cmd`'s output, or a failure if it runs for more than `secs` (it is killed then).
fn within(cmd: &mut Command, secs: u64) -> Output {
    let child =
        cmd.stdout(std::process::Stdio::piped()).stderr(std::process::Stdio::piped()).spawn().unwrap();
    let id = child.id();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(child.wait_with_output());
    });
    match rx.recv_timeout(std::time::Duration::from_secs(secs)) {
        Ok(out) => out.unwrap(),
        Err(_) => {
            let _ = Command::new("kill").args(["-9", &id.to_string()]).status();
            panic!("still running after {secs} s: {cmd:?}");
        }
    }
}

#[cfg(unix)]
#[test]
fn a_fifo_or_a_link_out_among_a_runs_files_is_refused_before_it_is_read() {
    use std::os::unix::fs::symlink;
    let dir = temp_dir("publish-fifo");
    let run_dir = run_folder(&dir);
    let mkfifo = |p: &Path| assert!(Command::new("mkfifo").arg(p).status().unwrap().success());
    let share = || {
        within(
            neurogen().arg("share").arg(&run_dir).arg("--out").arg(dir.join("site")).arg("--skip-unsafe"),
            60,
        )
    };
    // A FIFO where the run's statistics are: never waited on.
    let stats = run_dir.join("stats.csv");
    std::fs::rename(&stats, dir.join("stats.kept")).unwrap();
    mkfifo(&stats);
    refused(&share(), &["stats.csv", "not a regular file"]);
    std::fs::remove_file(&stats).unwrap();
    // A link out where the settings are: refused as such, never parsed (its text never shown).
    std::fs::write(dir.join("outside.toml"), "root:x:0:0:SECRET-LINE").unwrap();
    std::fs::rename(dir.join("stats.kept"), &stats).unwrap();
    let settings = run_dir.join("settings.toml");
    std::fs::rename(&settings, dir.join("settings.kept")).unwrap();
    symlink(dir.join("outside.toml"), &settings).unwrap();
    let err = refused(&share(), &["settings.toml", "leads out of the shared folder"]);
    assert!(!err.contains("SECRET-LINE"), "{err}");
    std::fs::remove_file(&settings).unwrap();
    std::fs::rename(dir.join("settings.kept"), &settings).unwrap();
    // Other readers: a FIFO for population.csv is refused by replay, not waited on.
    let population = run_dir.join("population.csv");
    std::fs::remove_file(&population).unwrap();
    mkfifo(&population);
    let replay = within(
        neurogen()
            .args(["replay", "--generation", "1", "--rank", "0", "--save"])
            .arg(dir.join("r.rrd"))
            .arg("--run")
            .arg(&run_dir),
        60,
    );
    refused(&replay, &["population.csv", "not a regular file"]);
    // A report.md that is a FIFO is refused by name, not shared as a folder of recordings.
    let study = dir.join("study");
    std::fs::create_dir_all(&study).unwrap();
    mkfifo(&study.join("report.md"));
    refused(
        &within(neurogen().arg("share").arg(&study).arg("--out").arg(dir.join("site2")), 60),
        &["report.md"],
    );
}

#[test]
fn a_study_whose_every_text_is_an_injection_is_shown_as_text() {
    let dir = temp_dir("publish-injection");
    let study = dir.join("study.toml");
    let evil = r#"a_b & *c* <script>alert(1)</script><img src=x onerror=alert(2)> {{body}} {{recordings}} [x](javascript:alert(3))"#;
    let text = format!(
        "title = '''{evil}\n<iframe src=//evil.example></iframe>'''\nseed = 1\nreplications = 1\ntest_lives = 2\n\
         report_generations = [0, 2]\n[settings]\n[[experiments]]\nname = \"e1\"\ntitle = '{evil}'\n\
         settings = {{ environment = \"env2\" }}\n"
    );
    std::fs::write(&study, text).unwrap();
    let out = dir.join("out");
    ok(&run(neurogen()
        .args(["reproduce", "--generations", "2", "--population", "10", "--config"])
        .arg(&study)
        .arg("--out")
        .arg(&out)));
    // In report.md every `<` of a user's text is escaped (`\<`): Markdown renders it as text.
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let raw = md
        .match_indices('<')
        .filter(|(i, _)| !md[..*i].ends_with('\\') && !md[*i..].starts_with("<recordings/"));
    assert_eq!(raw.count(), 0, "raw HTML in report.md:\n{md}");
    assert!(md.contains("\\<script\\>") && md.contains("\\[x\\](javascript"), "{md}");
    ok(&run(neurogen().arg("share").arg(&out).arg("--out").arg(dir.join("site"))));
    let page = std::fs::read_to_string(dir.join("site/index.html")).unwrap();
    for bad in
        ["<script>alert", "<img src=x", "<iframe src=//evil", "href=\"javascript:", "onerror=alert(2)>"]
    {
        assert!(!page.contains(bad), "`{bad}` on the page:\n{page}");
    }
    // The template's own elements, each once; the title's placeholders were not expanded.
    assert_eq!(page.matches("<script").count(), 2, "the recordings' data and page.js");
    assert_eq!(page.matches("<iframe").count(), 1);
    assert!(page.contains("{{body}}") && page.contains("&lt;script&gt;"), "{page}");
    assert!(
        page.contains("http-equiv=\"Content-Security-Policy\"") && page.contains("script-src &#39;self&#39;")
    );
    assert!(dir.join("site/page.js").is_file() && dir.join("site/page.css").is_file());
    // The title reads as it was written (Markdown's escapes are the report's, not the page's).
    assert!(page.contains("<h1>a_b &amp; *c* &lt;script&gt;"), "{page}");
}

#[cfg(unix)]
#[test]
fn no_writer_follows_a_link_planted_where_it_writes() {
    use std::os::unix::fs::symlink;
    let dir = temp_dir("publish-nofollow");
    let victim = dir.join("victim.txt");
    std::fs::write(&victim, "precious").unwrap();
    // The folder's lock file, a symlink to the victim: refused, the victim untouched.
    let out = dir.join("run");
    std::fs::create_dir_all(&out).unwrap();
    symlink(&victim, out.join(".neurogen.lock")).unwrap();
    let o = run(neurogen()
        .args(["evolve", "--generations", "1", "--population", "10", "--no-recording", "--out"])
        .arg(&out));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("symbolic link"), "{err}");
    assert!(err.contains("cannot write"), "a folder that cannot be written is not 'cannot read': {err}");
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    // Outputs planted as links are replaced, never written through.
    std::fs::remove_file(out.join(".neurogen.lock")).unwrap();
    let o = run(neurogen()
        .args(["evolve", "--generations", "1", "--population", "10", "--no-recording", "--out"])
        .arg(dir.join("run2")));
    ok(&o);
    std::fs::remove_dir_all(dir.join("run2")).unwrap();
    std::fs::create_dir_all(dir.join("run2")).unwrap();
    symlink(&victim, dir.join("run2/.population.csv.partial")).unwrap();
    let o = run(neurogen()
        .args(["evolve", "--generations", "1", "--population", "10", "--no-recording", "--out"])
        .arg(dir.join("run2")));
    assert!(!o.status.success() || std::fs::read_to_string(&victim).unwrap() == "precious");
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
}

#[test]
fn two_writers_of_one_recording_in_one_process_each_write_their_own_file() {
    let dir = temp_dir("publish-threads");
    let path = dir.join("same.rrd");
    let sinks = neurogen::log::Sinks { save: Some(path.clone()), ..Default::default() };
    let threads: Vec<_> = (0..4)
        .map(|_| {
            let sinks = sinks.clone();
            std::thread::spawn(move || {
                let sim =
                    neurogen::sim::Sim::from_settings(neurogen::spec::Settings::defaults().unwrap()).unwrap();
                let logger = neurogen::run::evolution_recording(&sim, Some(&sinks), None).unwrap();
                logger.finish().map_err(|e| format!("{e:#}"))
            })
        })
        .collect();
    for t in threads {
        assert_eq!(t.join().unwrap(), Ok(()));
    }
    assert_eq!(neurogen::log::check_whole_recording(&path), Ok(()));
    let left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "same.rrd")
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

/// A small file system of its own (tmpfs, as root), unmounted when dropped; None where mounting
/// is not allowed.
struct SmallDisk(PathBuf);

impl SmallDisk {
    fn mount(dir: &Path, size: &str) -> Option<SmallDisk> {
        std::fs::create_dir_all(dir).ok()?;
        let status = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir)
            .stderr(std::process::Stdio::null())
            .status()
            .ok()?;
        status.success().then(|| SmallDisk(dir.to_path_buf()))
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

#[test]
fn a_full_disk_leaves_no_recording_or_temporary_file_and_says_so() {
    let dir = temp_dir("publish-full");
    let Some(disk) = SmallDisk::mount(&dir.join("small"), "256k") else {
        eprintln!("skipped: cannot mount a tmpfs here (not root)");
        return;
    };
    let rrd = disk.0.join("x.rrd");
    let o = run(neurogen()
        .args(["evolve", "--generations", "30", "--population", "30", "--out"])
        .arg(dir.join("run"))
        .arg("--save")
        .arg(&rrd));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(
        err.contains("cannot write the recording")
            && err.contains("x.rrd")
            && err.contains("the disk is full"),
        "{err}"
    );
    let left: Vec<String> = std::fs::read_dir(&disk.0)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(left.is_empty(), "a full disk left {left:?}");
    // A run folder on the full disk: no temporary file left beside what was written.
    let o = run(neurogen()
        .args(["evolve", "--generations", "400", "--population", "100", "--no-recording", "--out"])
        .arg(disk.0.join("run")));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && (err.contains("disk is full") || err.contains("No space left")), "{err}");
    let left: Vec<String> = std::fs::read_dir(disk.0.join("run"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp") || n.ends_with(".part"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn report_md_links_its_recordings_from_its_own_folder() {
    let dir = temp_dir("publish-links-relative");
    ok(&run(neurogen()
        .current_dir(&dir)
        .args(["reproduce", "--experiments", "set1-env2", "--generations", "2", "--population", "10"])
        .args(["--replications", "1", "--out", "study", "--recordings", "recs"])));
    let md = std::fs::read_to_string(dir.join("study/report.md")).unwrap();
    assert!(md.contains("](<../recs/set1-env2.rrd>)"), "{md}");
    assert!(dir.join("study").join("../recs/set1-env2.rrd").is_file());
    // Shared, the recording is copied in and the page links the copy, not a path of this machine.
    ok(&run(neurogen().current_dir(&dir).args(["share", "study", "--out", "site"])));
    let page = std::fs::read_to_string(dir.join("site/index.html")).unwrap();
    assert!(dir.join("site/recordings/set1-env2.rrd").is_file());
    assert!(page.contains("<a href=\"recordings/set1-env2.rrd\">recordings/set1-env2.rrd</a>"), "{page}");
    assert!(!page.contains("../recs"), "{page}");
    let published = std::fs::read_to_string(dir.join("site/report.md")).unwrap();
    assert!(
        published.contains("](recordings/set1-env2.rrd)") && !published.contains("../recs"),
        "{published}"
    );
}

#[test]
fn a_run_stopped_in_generation_0_says_to_run_it_again() {
    let dir = temp_dir("publish-stopped-0");
    let out = dir.join("run");
    // Generation 0 of 100,000 long lives of the hand-made avoider's offspring takes seconds.
    let config = dir.join("long.toml");
    let avoider = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/genomes/avoider.json");
    std::fs::write(
        &config,
        format!(
            "[ga]\npopulation = 100\ngenerations = 5\nlife_steps = 20000\nseed_genome = \"{avoider}\"\n\
             [evaluation]\nlives = 1000\n[output]\npopulation = \"none\"\n"
        ),
    )
    .unwrap();
    let child = neurogen()
        .args(["evolve", "--no-recording", "--config"])
        .arg(&config)
        .arg("--out")
        .arg(&out)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(30);
    while !out.join(".neurogen.lock").exists() {
        assert!(std::time::Instant::now() < deadline, "the run did not start");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    // Past the handler's installation, well within generation 0.
    std::thread::sleep(std::time::Duration::from_millis(1000));
    assert!(Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap().success());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("after generation 0") && err.contains("run the same command again"), "{err}");
    assert!(!err.contains("--resume"), "no hint that would fail: {err}");
}
