//! The dashboard in a real browser: `huddle demo --web` serves the Rerun web viewer on
//! loopback, headless Chromium (Debian's, which `scripts/test.sh` installs) opens the one URL
//! the demo prints, and the test looks at what the page shows: the mission's plan, its
//! inclusion bars and its heat map, in the colours huddle draws them in — not a blank canvas,
//! the viewer's welcome screen or a page that failed to load.

use std::io::BufRead;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use huddle_tests::{Proc, rescue_dir, root, verify_rrd};

/// How many pixels of a screenshot are within a few levels of each of huddle's colours.
#[derive(Debug, Default, Clone, Copy, PartialEq)]
struct Seen {
    /// Robots' actions and bars (`[66, 133, 244]`).
    robot: usize,
    /// Medics' (`[219, 68, 55]`).
    medic: usize,
    /// The mechanic's (`[244, 160, 0]`).
    mechanic: usize,
    /// Heat-map cells of probability 0 (viridis' dark violet, `[68, 1, 84]`): every
    /// predicate is at most steps with probability 0, so a drawn heat map has many.
    heat_cell: usize,
}

impl Seen {
    fn of(path: &Path) -> Seen {
        let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        let channels = info.color_type.samples();
        assert!(channels >= 3 && info.bit_depth == png::BitDepth::Eight, "an 8-bit colour screenshot: {info:?}");
        let near = |px: &[u8], c: [u8; 3]| px.iter().zip(c).all(|(a, b)| a.abs_diff(b) <= 12);
        let mut seen = Seen::default();
        for px in buf[..info.buffer_size()].chunks_exact(channels) {
            seen.robot += near(px, [66, 133, 244]) as usize;
            seen.medic += near(px, [219, 68, 55]) as usize;
            seen.mechanic += near(px, [244, 160, 0]) as usize;
            seen.heat_cell += near(px, [68, 1, 84]) as usize;
        }
        seen
    }

    /// The mission's dashboard is on screen: a plan and inclusion bars with robots, medics and
    /// the mechanic, and the heat map.
    fn shows_the_mission(&self) -> bool {
        self.robot >= MIN_PIXELS && self.medic >= MIN_PIXELS && self.mechanic >= MIN_PIXELS && self.heat_cell >= MIN_PIXELS
    }
}

/// A few boxes' outlines and bars: far more than stray anti-aliasing of other colours (the
/// dashboard of the demo's mission shows 4,000 to 19,000 of each).
const MIN_PIXELS: usize = 1000;

fn python() -> PathBuf {
    std::env::var("HUDDLE_PYTHON").map(PathBuf::from).unwrap_or_else(|_| {
        let venv = root().join(".venv/bin/python");
        if venv.exists() { venv } else { PathBuf::from("python3") }
    })
}

#[test]
fn a_browser_opening_the_demos_one_url_sees_the_missions_plan_and_marginals() {
    let dir = tempfile::tempdir().unwrap();
    let (web, grpc) = (bus::free_loopback_port(), bus::free_loopback_port());
    let mut demo = Proc(
        Command::new(env!("CARGO_BIN_EXE_e2e-huddle"))
            .args(["demo", "--fast", "--mission", rescue_dir().to_str().unwrap()])
            .args(["--web", &web.to_string(), "--serve", &grpc.to_string()])
            .env("RERUN_ANALYTICS", "0")
            .current_dir(dir.path())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let (tx, lines) = mpsc::channel::<String>();
    let stdout = demo.0.stdout.take().unwrap();
    std::thread::spawn(move || {
        for line in std::io::BufReader::new(stdout).lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    // The demo prints the one URL to open, then runs the mission, then keeps serving.
    let mut account = Vec::new();
    let end = Instant::now() + Duration::from_secs(180);
    let mut url = None;
    while !account.iter().any(|l: &String| l.starts_with("the demo is over")) {
        let left = end.checked_duration_since(Instant::now()).unwrap_or_else(|| panic!("the demo did not finish:\n{}", account.join("\n")));
        match lines.recv_timeout(left) {
            Ok(line) => {
                if let Some(rest) = line.trim().strip_prefix("dashboard: open ") {
                    url = rest.strip_suffix(" in a browser").map(str::to_string);
                }
                account.push(line);
            }
            Err(_) => panic!("the demo stopped before it was over:\n{}", account.join("\n")),
        }
    }
    let url = url.unwrap_or_else(|| panic!("the demo names the dashboard's URL:\n{}", account.join("\n")));
    let expected = format!("http://127.0.0.1:{web}/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A{grpc}%2Fproxy");
    assert_eq!(url, expected, "the web viewer, on loopback, pointed at the demo's gRPC server");

    // Headless Chromium, screenshotting every few seconds until the dashboard is on screen.
    let shots = dir.path().join("shots");
    std::fs::create_dir(&shots).unwrap();
    let browser = Proc(
        Command::new(python())
            .arg(root().join("tests/browser/watch.py"))
            .args([url.as_str(), shots.to_str().unwrap(), "240"])
            .stderr(std::fs::File::create(dir.path().join("browser.log")).unwrap())
            .spawn()
            .unwrap(),
    );
    let started = Instant::now();
    let mut looked = 0;
    let mut last = None;
    let found = loop {
        let next = shots.join(format!("shot-{looked:02}.png"));
        if next.exists() {
            let seen = Seen::of(&next);
            eprintln!("{} at {:.0?}: {seen:?}", next.display(), started.elapsed());
            looked += 1;
            last = Some((next.clone(), seen));
            if seen.shows_the_mission() {
                break Some((next, seen));
            }
            continue;
        }
        if started.elapsed() > Duration::from_secs(250) {
            break None;
        }
        std::thread::sleep(Duration::from_millis(300));
    };
    std::fs::write(shots.join("stop"), b"").unwrap();
    let mut browser = browser;
    let _ = browser.0.wait();
    let out = std::fs::read_to_string(dir.path().join("browser.log")).unwrap_or_default();
    let (shot, seen) = found.unwrap_or_else(|| {
        let kept = std::env::temp_dir().join("huddle-browser-test-last.png");
        if let Some((p, _)) = &last {
            let _ = std::fs::copy(p, &kept);
        }
        panic!(
            "after {looked} screenshots the page never showed the mission (last: {:?}, kept at {}); the browser said:\n{out}",
            last.map(|(_, s)| s),
            kept.display()
        )
    });
    eprintln!("the dashboard was on screen after {:.0?} ({}): {seen:?}", started.elapsed(), shot.display());
    // To look at it: HUDDLE_BROWSER_SHOT=dashboard.png keeps the screenshot that passed.
    if let Some(keep) = std::env::var_os("HUDDLE_BROWSER_SHOT") {
        std::fs::copy(&shot, &keep).unwrap();
    }

    // Ctrl-C ends the demo cleanly, and its recording is complete.
    demo.signal("INT");
    let status = demo.0.wait().unwrap();
    assert!(status.success(), "huddle demo --web exits 0 on Ctrl-C, not {status}");
    verify_rrd(&dir.path().join("huddle-demo.rrd"));
}
