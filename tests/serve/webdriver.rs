//! The page live, in headless Chromium driven over WebDriver (Debian's `chromium-driver`): it
//! swaps in each new picture without a blank moment, scrubs with the slider and keeps the chosen
//! frame for later saves, shows and clears the error overlay, and reconnects by itself when the
//! watch restarts. Skipped with a message without chromedriver, except in CI.

use std::net::TcpListener;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use super::*;
use crate::util::*;
use crate::watch::save_by_rename;

/// A chromedriver process with one browser session.
struct Browser {
    driver: Child,
    base: String,
    session: String,
    _profile: tempfile::TempDir,
}

fn post(url: &str, body: &Value) -> Value {
    let mut r = agent()
        .post(url)
        .header("content-type", "application/json")
        .send(body.to_string())
        .unwrap_or_else(|e| panic!("POST {url}: {e}"));
    serde_json::from_str(&r.body_mut().read_to_string().unwrap()).unwrap()
}

impl Browser {
    fn start(chromium: &Path, chromedriver: &Path) -> Browser {
        let port = TcpListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        let driver = Command::new(chromedriver)
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start chromedriver");
        let base = format!("http://127.0.0.1:{port}");
        let start = Instant::now();
        while agent().get(&format!("{base}/status")).call().is_err() {
            assert!(
                start.elapsed() < Duration::from_secs(20),
                "chromedriver did not start"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
        let profile = tempfile::tempdir().unwrap();
        let flags = super::browser::CHROMIUM_FLAGS;
        let mut args: Vec<String> = flags.iter().map(|a| a.to_string()).collect();
        args.push(format!("--user-data-dir={}", profile.path().display()));
        let caps = serde_json::json!({"capabilities": {"alwaysMatch": {
            "goog:chromeOptions": {"binary": chromium.to_str().unwrap(), "args": args}
        }}});
        let r = post(&format!("{base}/session"), &caps);
        let session = r["value"]["sessionId"]
            .as_str()
            .unwrap_or_else(|| panic!("{r}"))
            .to_string();
        Browser {
            driver,
            base,
            session,
            _profile: profile,
        }
    }

    fn open(&self, url: &str) {
        post(
            &format!("{}/session/{}/url", self.base, self.session),
            &serde_json::json!({"url": url}),
        );
    }

    /// Runs `script` (a function body) in the page and returns its value.
    fn eval(&self, script: &str) -> Value {
        let url = format!("{}/session/{}/execute/sync", self.base, self.session);
        post(&url, &serde_json::json!({"script": script, "args": []}))["value"].clone()
    }

    /// Waits (at most 20 s) until `script` returns true.
    fn until(&self, what: &str, script: &str) {
        let start = Instant::now();
        while self.eval(script) != Value::Bool(true) {
            assert!(
                start.elapsed() < Duration::from_secs(20),
                "timed out waiting for {what}"
            );
            std::thread::sleep(Duration::from_millis(25));
        }
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = agent()
            .delete(&format!("{}/session/{}", self.base, self.session))
            .call();
        let _ = self.driver.kill();
        let _ = self.driver.wait();
    }
}

fn find(name: &str) -> Option<std::path::PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(name))
        .find(|p| p.is_file())
}

const PICTURE: &str = "const p = document.getElementById('picture');";

#[test]
fn the_live_page_swaps_scrubs_shows_errors_and_reconnects() {
    let (Some(chromium), Some(chromedriver)) = (super::browser::chromium(), find("chromedriver"))
    else {
        assert!(
            !super::browser::in_ci(),
            "CI is set but chromium or chromedriver is missing"
        );
        eprintln!(
            "SKIPPED serve::webdriver: no chromium and chromedriver (apt-get install chromium-driver)"
        );
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "page.ron", &animated_scene(1, (96, 48)));
    let out = dir.path().join("out");
    let (w, base) = serve(&scene, &out, &[]);
    let events = Events::connect(&base);
    let v1 = events.preview_after(0, "full");
    let browser = Browser::start(&chromium, &chromedriver);
    browser.open(&format!("{base}/"));
    browser.until(
        "the connected dot",
        "return document.getElementById('dot').className === 'ok';",
    );
    browser.until(
        "the first picture",
        &format!("{PICTURE} return p.complete && p.naturalWidth === 96;"),
    );

    // Every change of the picture area leaves a decoded picture in place: no blank moment.
    browser.eval(
        "window.gaps = 0; window.swaps = 0;
         new MutationObserver(() => {
           window.swaps++;
           const p = document.getElementById('picture');
           if (!p || !p.complete || p.naturalWidth === 0) window.gaps++;
         }).observe(document.getElementById('stage'), {childList: true, subtree: true, attributes: true});",
    );
    save_by_rename(&scene, &animated_scene(2, (96, 48)));
    let v2 = events.preview_after(v1, "full");
    browser.until(
        "the edited picture",
        &format!("{PICTURE} return p.src.includes('v={v2}&s=full');"),
    );
    assert_eq!(browser.eval("return window.gaps;"), 0);
    assert!(browser.eval("return window.swaps;").as_u64() > Some(0));

    // Scrubbing shows /frame.png; releasing keeps that frame for the next save.
    browser.eval(
        "const s = document.getElementById('time'); s.value = '1';
                  s.dispatchEvent(new Event('input')); s.dispatchEvent(new Event('change'));",
    );
    browser.until(
        "the scrubbed frame",
        &format!("{PICTURE} return p.src.includes('frame.png?frame=1&v={v2}');"),
    );
    browser.until("the readout", "return document.getElementById('readout').textContent.startsWith('frame 1/4 · t = 0.25 s');");
    save_by_rename(&scene, &animated_scene(3, (96, 48)));
    let v3 = events.preview_after(v2, "full");
    browser.until(
        "the kept frame of the new version",
        &format!("{PICTURE} return p.src.includes('frame.png?frame=1&v={v3}');"),
    );

    // A broken save shows the overlay over the last picture; the fix clears it.
    let broken = animated_scene(4, (96, 48)).replace("p1: (1, 2)", "p1: (1, 2) oops");
    std::fs::write(&scene, &broken).unwrap();
    let (line, col) = line_col_of(&broken, "oops");
    browser.until(
        "the overlay",
        &format!(
            "return !document.getElementById('error').classList.contains('hidden') &&
                document.getElementById('error-at').textContent === 'line {line}, column {col}';"
        ),
    );
    assert_eq!(
        browser.eval(&format!("{PICTURE} return p.naturalWidth;")),
        96
    );
    std::fs::write(&scene, animated_scene(5, (96, 48))).unwrap();
    browser.until(
        "the cleared overlay",
        "return document.getElementById('error').classList.contains('hidden');",
    );

    // The watch stops: the dot says so; a new watch on the same address: back by itself.
    w.interrupt();
    browser.until(
        "the reconnecting dot",
        "return document.getElementById('dot').className === 'retry';",
    );
    let addr = base.trim_start_matches("http://");
    let again = crate::watch::Watch::start(&scene, &out, &["--serve", addr]);
    browser.until(
        "the connected dot again",
        "return document.getElementById('dot').className === 'ok';",
    );
    browser.until(
        "the new server's picture",
        &format!("{PICTURE} return p.src.includes('v=1&s=full') || p.src.includes('frame=1&v=1');"),
    );
    again.interrupt();
}
