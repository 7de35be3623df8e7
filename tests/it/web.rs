//! `share`, `serve` and `--serve-web` as a user drives them: the folder a study, a run or some
//! recordings become, what is refused (exit 2, nothing written), and the static server's answers.
//! That the pages render in a real browser is tested in `tests/browser` (headless Chromium).

use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::Path;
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
fn refused(out: &Output, expect: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    for e in expect {
        assert!(err.contains(e), "`{e}` not in: {err}");
    }
}

fn small_study(dir: &Path) -> std::path::PathBuf {
    let study = dir.join("study");
    let args = ["reproduce", "--generations", "3", "--population", "10", "--replications", "2", "--out"];
    ok(&run(neurogen().args(args).arg(&study)));
    study
}

#[test]
fn a_study_becomes_a_page_with_its_report_figures_and_recordings() {
    let dir = temp_dir("web-study");
    let study = small_study(&dir);
    let said = ok(&run(neurogen().arg("share").arg(&study)));
    let site = dir.join("study-web");
    assert!(said.contains("4 recordings"), "{said}");
    let page = std::fs::read_to_string(site.join("index.html")).unwrap();
    for name in ["set1-env1", "set1-env2", "set1-env3", "set2-env1-modular"] {
        assert!(page.contains(&format!("<td>{name}</td>")), "no table row for {name}");
        assert!(site.join(format!("recordings/{name}.rrd")).is_file());
        assert!(page.contains(&format!("\"path\":\"recordings/{name}.rrd\"")));
        let figure = format!("figures/{name}-a-fitness.png");
        assert!(page.contains(&format!("src=\"{figure}\"")) && site.join(&figure).is_file());
    }
    // Every path on the page is relative, and nothing names this machine's folders.
    assert!(!page.contains(dir.to_str().unwrap()), "an absolute path in the page");
    assert!(!page.contains("src=\"/") && !page.contains("href=\"/"));
    // The viewer is the one the program carries, whole.
    let wasm = std::fs::metadata(site.join("viewer/re_viewer_bg.wasm")).unwrap().len();
    assert!(wasm > 10_000_000, "{wasm} bytes");
    for f in ["viewer/index.html", "viewer/re_viewer.js", "report.md", "report.csv"] {
        assert!(site.join(f).is_file(), "{f}");
    }
    // Written again only when asked, and only over a share.
    refused(&run(neurogen().arg("share").arg(&study)), &["--out", "--replace"]);
    ok(&run(neurogen().arg("share").arg(&study).arg("--replace")));
    let foreign = dir.join("foreign");
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::write(foreign.join("notes.txt"), "mine").unwrap();
    refused(
        &run(neurogen().arg("share").arg(&study).arg("--out").arg(&foreign).arg("--replace")),
        &["--out"],
    );
    assert_eq!(std::fs::read_to_string(foreign.join("notes.txt")).unwrap(), "mine");
    refused(&run(neurogen().arg("share").arg(&study).arg("--out").arg(&dir)), &["--out", "holds"]);
}

#[test]
fn a_report_that_links_a_missing_file_is_refused_and_nothing_is_written() {
    let dir = temp_dir("web-missing");
    let study = small_study(&dir);
    std::fs::remove_file(study.join("figures/set1-env2-b-before.png")).unwrap();
    let out = dir.join("site");
    refused(
        &run(neurogen().arg("share").arg(&study).arg("--out").arg(&out)),
        &["report.md", "figures/set1-env2-b-before.png", "neurogen report"],
    );
    assert!(!out.exists());
    let leftovers: Vec<_> = std::fs::read_dir(&dir).unwrap().flatten().map(|e| e.file_name()).collect();
    assert_eq!(leftovers, ["study"], "a partial folder was left");
}

#[test]
fn a_run_folder_and_a_folder_of_recordings_are_shared_too() {
    let dir = temp_dir("web-run");
    let run_dir = dir.join("runs/env2");
    let rrd = dir.join("rec/env2.rrd");
    let args = ["evolve", "--generations", "4", "--population", "10", "--out"];
    ok(&run(neurogen().args(args).arg(&run_dir).arg("--save").arg(&rrd)));
    let said = ok(&run(neurogen().arg("share").arg(&run_dir).arg("--out").arg(dir.join("run-site"))));
    assert!(said.contains("holds no recording") && said.contains("--recording"), "{said}");
    ok(&run(neurogen()
        .arg("share")
        .arg(&run_dir)
        .arg("--recording")
        .arg(&rrd)
        .arg("--out")
        .arg(dir.join("site"))));
    let page = std::fs::read_to_string(dir.join("site/index.html")).unwrap();
    assert!(page.contains("Run env2") && page.contains("<td>4</td>"), "no title or last generation");
    assert!(
        page.contains("\"path\":\"recordings/env2.rrd\"") && dir.join("site/recordings/env2.rrd").is_file()
    );
    assert!(dir.join("site/stats.csv").is_file() && dir.join("site/best.json").is_file());
    // A recording kept in the run's folder is shown, and a share written inside the folder is not
    // shared again by the next one.
    std::fs::copy(&rrd, run_dir.join("env2.rrd")).unwrap();
    for _ in 0..2 {
        ok(&run(neurogen().args(["share", ".", "--out", "inside", "--replace"]).current_dir(&run_dir)));
    }
    let inside: Vec<_> = std::fs::read_dir(run_dir.join("inside/recordings")).unwrap().flatten().collect();
    assert_eq!(inside.len(), 1, "an earlier share's recording shared again");
    ok(&run(neurogen().arg("share").arg(dir.join("rec")).arg("--out").arg(dir.join("rec-site"))));
    assert!(dir.join("rec-site/recordings/env2.rrd").is_file());
    // Nothing to share, or not a recording: refused, nothing written.
    std::fs::create_dir_all(dir.join("empty")).unwrap();
    refused(&run(neurogen().arg("share").arg(dir.join("empty"))), &["nothing to share"]);
    assert!(!dir.join("empty-web").exists());
    refused(
        &run(neurogen().arg("share").arg(&run_dir).arg("--recording").arg(run_dir.join("stats.csv"))),
        &["--recording", ".rrd"],
    );
    refused(&run(neurogen().arg("share").arg(dir.join("missing"))), &["DIR", "missing"]);
    // `.` is shared beside the folder it is.
    ok(&run(neurogen().args(["share", "."]).current_dir(&run_dir)));
    assert!(dir.join("runs/env2-web/index.html").is_file(), "`.` is shared as env2-web beside it");
}

pub(crate) fn free_port() -> u16 {
    TcpListener::bind(("127.0.0.1", 0)).unwrap().local_addr().unwrap().port()
}

/// The status line and headers of a GET, once the server answers.
fn get(port: u16, path: &str) -> String {
    for _ in 0..100 {
        if let Ok(mut s) = TcpStream::connect(("127.0.0.1", port)) {
            write!(s, "GET {path} HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n").unwrap();
            let mut head = Vec::new();
            let mut byte = [0u8; 1];
            while !head.ends_with(b"\r\n\r\n") && s.read(&mut byte).unwrap() == 1 {
                head.push(byte[0]);
            }
            return String::from_utf8_lossy(&head).into_owned();
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    panic!("nothing listens on {port}");
}

#[test]
fn serve_answers_with_the_folder_and_nothing_outside_it() {
    let dir = temp_dir("web-serve");
    refused(&run(neurogen().arg("serve").arg(&dir)), &["index.html", "neurogen share"]);
    std::fs::create_dir_all(dir.join("viewer")).unwrap();
    std::fs::write(dir.join("index.html"), "<p>page</p>").unwrap();
    std::fs::write(dir.join("viewer/re_viewer_bg.wasm"), b"\0asm").unwrap();
    let port = free_port();
    let mut server = neurogen().arg("serve").arg(&dir).arg("--port").arg(port.to_string()).spawn().unwrap();
    let answers = [get(port, "/"), get(port, "/viewer/re_viewer_bg.wasm"), get(port, "/../etc/passwd")];
    let taken = run(neurogen().arg("serve").arg(&dir).arg("--port").arg(port.to_string()));
    server.kill().unwrap();
    server.wait().unwrap();
    assert!(answers[0].starts_with("HTTP/1.1 200") && answers[0].contains("text/html"), "{}", answers[0]);
    assert!(answers[1].contains("application/wasm"), "{}", answers[1]);
    assert!(answers[2].starts_with("HTTP/1.1 404"), "{}", answers[2]);
    refused(&taken, &["--port", &port.to_string()]);
}

#[test]
fn serve_web_refuses_a_taken_port_before_any_work() {
    let dir = temp_dir("web-port");
    let holder = TcpListener::bind(("127.0.0.1", 0)).unwrap();
    let port = holder.local_addr().unwrap().port().to_string();
    for flag in ["--web-port", "--grpc-port"] {
        let out = run(neurogen()
            .args(["evolve", "--generations", "2", "--serve-web", flag, &port, "--out"])
            .arg(dir.join("run")));
        refused(&out, &[flag, &port, "free port"]);
        assert!(!dir.join("run").exists(), "{flag}: the run's folder was made");
    }
    let same = run(neurogen().args(["evolve", "--serve-web", "--web-port", "9999", "--grpc-port", "9999"]));
    refused(&same, &["--grpc-port"]);
    let listed = run(neurogen().args(["reproduce", "--list", "--serve-web"]));
    refused(&listed, &["--serve-web", "--list"]);
    let without = run(neurogen().args(["evolve", "--web-port", "9999"]));
    assert_eq!(without.status.code(), Some(2), "--web-port without --serve-web");
}
