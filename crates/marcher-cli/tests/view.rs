//! End to end: `marcher view` under a private Xvfb server. The test starts the real binary,
//! waits for its first full-resolution picture, screenshots the window and checks the
//! fractal is there, drags the mouse and checks the picture changed, resets the camera with
//! R, flies with W, asks the window to close (the viewer must ask about the unsaved
//! change), cancels with Esc, saves with Ctrl+S, copies the scene with Ctrl+Shift+C and
//! pastes it back over X11, flies again, closes, answers N, and
//! expects a clean exit with the file as saved. Another test destroys the window from
//! another X11 client and expects a clean exit with a message, not a panic.
//!
//! Needs `Xvfb` (and Mesa for OpenGL); `scripts/test` installs both when run as root.
//! Without Xvfb the test fails and says so, unless `MARCHER_SKIP_VIEW_TEST=1`.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use x11rb::connection::Connection;
use x11rb::protocol::xproto::{
    AtomEnum, ClientMessageEvent, ConnectionExt as _, EventMask, ImageFormat, InputFocus, Window,
};
use x11rb::protocol::xtest::ConnectionExt as _;
use x11rb::rust_connection::RustConnection;

/// Kills the child processes when the test ends, however it ends; then removes the
/// killed server's lock and socket files, which only a server that exits by itself
/// removes.
struct Children(Vec<Child>, u32);

impl Drop for Children {
    fn drop(&mut self) {
        // The viewer first, then its server.
        for c in self.0.iter_mut().rev() {
            let _ = c.kill();
            let _ = c.wait();
        }
        let n = self.1;
        let _ = std::fs::remove_file(format!("/tmp/.X{n}-lock"));
        let _ = std::fs::remove_file(format!("/tmp/.X11-unix/X{n}"));
    }
}

fn find_in_path(program: &str) -> Option<PathBuf> {
    std::env::var_os("PATH")?
        .to_str()?
        .split(':')
        .map(|d| Path::new(d).join(program))
        .find(|p| p.is_file())
}

/// Starts Xvfb on a display number nobody uses; returns it and the display.
fn start_xvfb(xvfb: &Path) -> (Child, u32) {
    // One start at a time in this process, so two tests never race for a number.
    static STARTING: Mutex<()> = Mutex::new(());
    let _one = STARTING.lock().unwrap_or_else(|e| e.into_inner());
    for n in 90..250u32 {
        // A display is taken while its lock names a live process (a stale lock is one
        // Xvfb replaces by itself).
        let lock = std::fs::read_to_string(format!("/tmp/.X{n}-lock")).ok();
        if lock.is_some_and(|pid| Path::new(&format!("/proc/{}", pid.trim())).exists()) {
            continue;
        }
        let mut child = Command::new(xvfb)
            .args([
                &format!(":{n}"),
                "-screen",
                "0",
                "1024x768x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start Xvfb");
        let deadline = Instant::now() + Duration::from_secs(15);
        while Instant::now() < deadline {
            if let Ok(Some(_)) = child.try_wait() {
                break; // lost a race for this display: try the next one
            }
            if Path::new(&format!("/tmp/.X11-unix/X{n}")).exists()
                && RustConnection::connect(Some(&format!(":{n}"))).is_ok()
            {
                // Still ours: another process's server would have made this one exit.
                std::thread::sleep(Duration::from_millis(100));
                if let Ok(None) = child.try_wait() {
                    return (child, n);
                }
                break;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        let _ = child.kill();
        let _ = child.wait();
    }
    panic!("could not start Xvfb on any display from :90 to :249");
}

/// The viewer's stderr lines, as they come, and all of them for failure messages.
struct Log {
    rx: mpsc::Receiver<String>,
    all: Arc<Mutex<Vec<String>>>,
}

impl Log {
    fn new(stderr: std::process::ChildStderr) -> Self {
        let (tx, rx) = mpsc::channel();
        let all = Arc::new(Mutex::new(Vec::new()));
        let keep = all.clone();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                keep.lock().unwrap().push(line.clone());
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        Log { rx, all }
    }

    fn dump(&self) -> String {
        self.all.lock().unwrap().join("\n")
    }

    /// Waits for a line for which `want` holds, failing after `limit`.
    fn wait_for(&self, what: &str, limit: Duration, want: impl Fn(&str) -> bool) -> String {
        let deadline = Instant::now() + limit;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.rx.recv_timeout(left) {
                Ok(line) if want(&line) => return line,
                Ok(_) => {}
                Err(_) => panic!(
                    "timed out after {limit:?} waiting for {what}; the viewer said:\n{}",
                    self.dump()
                ),
            }
        }
    }

    /// Waits for a full-resolution picture of a request after `after`; returns its id.
    fn wait_for_full_frame(&self, after: u64) -> u64 {
        let line = self.wait_for(
            &format!("a full-resolution picture of a request after {after}"),
            Duration::from_secs(90),
            |l| frame_request(l).is_some_and(|r| r > after) && l.contains(" scale=1 "),
        );
        frame_request(&line).unwrap()
    }
}

fn frame_request(line: &str) -> Option<u64> {
    let rest = line.strip_prefix("marcher-view: frame request=")?;
    rest.split(' ').next()?.parse().ok()
}

/// The window of process `pid` among the root's children.
fn find_window(conn: &RustConnection, root: Window, pid: u32) -> Option<Window> {
    let pid_atom = conn
        .intern_atom(false, b"_NET_WM_PID")
        .ok()?
        .reply()
        .ok()?
        .atom;
    let tree = conn.query_tree(root).ok()?.reply().ok()?;
    tree.children.into_iter().find(|&w| {
        conn.get_property(false, w, pid_atom, AtomEnum::CARDINAL, 0, 1)
            .ok()
            .and_then(|c| c.reply().ok())
            .and_then(|r| r.value32().and_then(|mut v| v.next()))
            == Some(pid)
            && conn
                .get_window_attributes(w)
                .ok()
                .and_then(|c| c.reply().ok())
                .is_some_and(|a| a.map_state == x11rb::protocol::xproto::MapState::VIEWABLE)
    })
}

/// An RGB screenshot of the window.
struct Shot {
    width: usize,
    height: usize,
    rgb: Vec<[u8; 3]>,
}

impl Shot {
    fn take(conn: &RustConnection, w: Window) -> Shot {
        let g = conn.get_geometry(w).unwrap().reply().unwrap();
        let img = conn
            .get_image(ImageFormat::Z_PIXMAP, w, 0, 0, g.width, g.height, !0)
            .unwrap()
            .reply()
            .unwrap();
        assert_eq!(img.depth, 24, "a 24-bit screen");
        let rgb = img
            .data
            .chunks_exact(4)
            .map(|p| [p[2], p[1], p[0]])
            .collect();
        Shot {
            width: g.width as usize,
            height: g.height as usize,
            rgb,
        }
    }

    /// The pixels of the picture area: right of the side panel, between the bars.
    fn picture(&self) -> Vec<[u8; 3]> {
        let (x0, x1) = (360, self.width.saturating_sub(10));
        let (y0, y1) = (40, self.height.saturating_sub(40));
        (y0..y1)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .map(|(x, y)| self.rgb[y * self.width + x])
            .collect()
    }

    fn save(&self, path: &Path) {
        let film = marcher_render::Film {
            width: self.width as u32,
            height: self.height as u32,
            color: self
                .rgb
                .iter()
                .map(|p| p.map(|c| c as f32 / 255.0))
                .collect(),
            aovs: None,
        };
        marcher_render::write_png(
            path,
            &film,
            marcher_core::scene::Encoding::Linear.into(),
            8,
            None,
        )
        .unwrap();
    }
}

/// Screenshots the window until `done` says yes (or ten seconds pass); the last shot and
/// what `done` measured on it.
fn shot_until<T>(
    conn: &RustConnection,
    window: Window,
    done: impl Fn(&Shot) -> (bool, T),
) -> (Shot, T) {
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        std::thread::sleep(Duration::from_millis(200));
        let shot = Shot::take(conn, window);
        let (ok, measure) = done(&shot);
        if ok || Instant::now() > deadline {
            return (shot, measure);
        }
    }
}

/// The share of the picture that differs from its corner pixel, and its number of colours.
fn fractal_measure(pic: &[[u8; 3]]) -> (f64, usize) {
    let background = pic[0];
    let differs = pic
        .iter()
        .filter(|p| (0..3).any(|i| p[i].abs_diff(background[i]) > 40))
        .count() as f64
        / pic.len().max(1) as f64;
    let mut colours = pic.to_vec();
    colours.sort();
    colours.dedup();
    (differs, colours.len())
}

/// Mean absolute difference per channel between two pictures.
fn difference(a: &[[u8; 3]], b: &[[u8; 3]]) -> f64 {
    assert_eq!(a.len(), b.len());
    let sum: u64 = a
        .iter()
        .zip(b)
        .map(|(p, q)| (0..3).map(|i| p[i].abs_diff(q[i]) as u64).sum::<u64>())
        .sum();
    sum as f64 / (3 * a.len().max(1)) as f64
}

fn keycode(conn: &RustConnection, keysym: u32) -> u8 {
    let setup = conn.setup();
    let (min, max) = (setup.min_keycode, setup.max_keycode);
    let map = conn
        .get_keyboard_mapping(min, max - min + 1)
        .unwrap()
        .reply()
        .unwrap();
    let per = map.keysyms_per_keycode as usize;
    let i = map
        .keysyms
        .chunks(per)
        .position(|syms| syms.contains(&keysym))
        .unwrap_or_else(|| panic!("no keycode for keysym {keysym:#x}"));
    min + i as u8
}

fn key(conn: &RustConnection, root: Window, code: u8, hold: Duration) {
    conn.xtest_fake_input(2, code, 0, root, 0, 0, 0).unwrap(); // KeyPress
    conn.flush().unwrap();
    std::thread::sleep(hold);
    conn.xtest_fake_input(3, code, 0, root, 0, 0, 0).unwrap(); // KeyRelease
    conn.flush().unwrap();
}

fn pointer_to(conn: &RustConnection, root: Window, x: i16, y: i16) {
    conn.xtest_fake_input(6, 0, 0, root, x, y, 0).unwrap(); // MotionNotify, absolute
    conn.flush().unwrap();
}

/// A viewer running on its own Xvfb server.
struct Session {
    children: std::cell::RefCell<Children>,
    log: Log,
    display: String,
    pid: u32,
}

impl Session {
    /// Starts Xvfb, then `marcher view ARGS` on it in `dir`; `None` when Xvfb is missing
    /// and the test may be skipped.
    fn start(dir: &Path, args: &[&str]) -> Option<Session> {
        let Some(xvfb) = find_in_path("Xvfb") else {
            if std::env::var_os("MARCHER_SKIP_VIEW_TEST").is_some_and(|v| v == "1") {
                eprintln!("skipped: Xvfb not installed and MARCHER_SKIP_VIEW_TEST=1");
                return None;
            }
            panic!(
                "the viewer's end-to-end test needs Xvfb: apt-get install xvfb libgl1-mesa-dri \
                 libegl1 libxkbcommon-x11-0 (scripts/test does this when run as root), or set \
                 MARCHER_SKIP_VIEW_TEST=1 to skip it"
            );
        };
        let (xvfb, display) = start_xvfb(&xvfb);
        let mut children = Children(vec![xvfb], display);
        let display = format!(":{display}");
        let mut viewer = Command::new(env!("CARGO_BIN_EXE_marcher"))
            .arg("view")
            .args(args)
            .env("DISPLAY", &display)
            .env_remove("WAYLAND_DISPLAY")
            .env("LIBGL_ALWAYS_SOFTWARE", "1")
            .env("MARCHER_VIEW_LOG", "1")
            .current_dir(dir)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start marcher view");
        let pid = viewer.id();
        let log = Log::new(viewer.stderr.take().unwrap());
        children.0.push(viewer);
        Some(Session {
            children: std::cell::RefCell::new(children),
            log,
            display,
            pid,
        })
    }

    /// Whether the viewer is still running.
    fn running(&self) -> bool {
        let mut children = self.children.borrow_mut();
        children.0.last_mut().unwrap().try_wait().unwrap().is_none()
    }

    /// Connects to the server and finds the viewer's window.
    fn window(&self) -> (RustConnection, Window, Window) {
        let (conn, screen) = RustConnection::connect(Some(&self.display)).expect("connect to Xvfb");
        let root = conn.setup().roots[screen].root;
        let deadline = Instant::now() + Duration::from_secs(10);
        let window = loop {
            if let Some(w) = find_window(&conn, root, self.pid) {
                break w;
            }
            assert!(
                Instant::now() < deadline,
                "no window of the viewer:\n{}",
                self.log.dump()
            );
            std::thread::sleep(Duration::from_millis(100));
        };
        (conn, root, window)
    }

    /// Waits for the viewer to exit; its status.
    fn wait_exit(&self, limit: Duration) -> std::process::ExitStatus {
        let deadline = Instant::now() + limit;
        loop {
            let status = self.children.borrow_mut().0.last_mut().unwrap().try_wait();
            if let Some(s) = status.unwrap() {
                return s;
            }
            assert!(
                Instant::now() < deadline,
                "the viewer did not exit:\n{}",
                self.log.dump()
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

/// The CLIPBOARD selection as UTF-8 text, asked for as any X11 client pastes.
fn clipboard_text(conn: &RustConnection, root: Window) -> String {
    use x11rb::protocol::Event;
    use x11rb::protocol::xproto::{CreateWindowAux, WindowClass};
    let atom = |name: &[u8]| conn.intern_atom(false, name).unwrap().reply().unwrap().atom;
    let (clipboard, utf8, property) = (
        atom(b"CLIPBOARD"),
        atom(b"UTF8_STRING"),
        atom(b"MARCHER_TEST_PASTE"),
    );
    let me = conn.generate_id().unwrap();
    conn.create_window(
        0,
        me,
        root,
        0,
        0,
        1,
        1,
        0,
        WindowClass::INPUT_ONLY,
        0,
        &CreateWindowAux::new(),
    )
    .unwrap();
    conn.convert_selection(me, clipboard, utf8, property, x11rb::CURRENT_TIME)
        .unwrap();
    conn.flush().unwrap();
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        assert!(
            Instant::now() < deadline,
            "no answer from the clipboard's owner"
        );
        match conn.poll_for_event().unwrap() {
            Some(Event::SelectionNotify(e)) if e.requestor == me => {
                assert_ne!(
                    e.property,
                    x11rb::NONE,
                    "the clipboard's owner refused the text"
                );
                break;
            }
            Some(_) => {}
            None => std::thread::sleep(Duration::from_millis(20)),
        }
    }
    let reply = conn
        .get_property(false, me, property, AtomEnum::ANY, 0, u32::MAX / 4)
        .unwrap()
        .reply()
        .unwrap();
    String::from_utf8(reply.value).expect("UTF-8 text")
}

/// Asks the window to close, as a window manager's close button does.
fn close_window(conn: &RustConnection, window: Window) {
    let protocols = conn
        .intern_atom(false, b"WM_PROTOCOLS")
        .unwrap()
        .reply()
        .unwrap()
        .atom;
    let delete = conn
        .intern_atom(false, b"WM_DELETE_WINDOW")
        .unwrap()
        .reply()
        .unwrap()
        .atom;
    let event = ClientMessageEvent::new(32, window, protocols, [delete, 0, 0, 0, 0]);
    conn.send_event(false, window, EventMask::NO_EVENT, event)
        .unwrap();
    conn.flush().unwrap();
}

const SMALL: &str =
    "version = 1\n[image]\nwidth = 320\nheight = 240\n[fractal]\ntype = \"quat_julia\"\n";

#[test]
fn the_viewer_shows_the_fractal_reacts_to_input_and_closes_cleanly() {
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("view-e2e");
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();
    let scene = out.join("small.toml");
    std::fs::write(&scene, SMALL).unwrap();
    let Some(session) = Session::start(&out, &[scene.to_str().unwrap()]) else {
        return;
    };
    let log = &session.log;
    let first = log.wait_for_full_frame(0);
    assert!(
        log.dump().contains(" scale=1 size=320x240 "),
        "the window fits the scene's picture size:\n{}",
        log.dump()
    );
    let (conn, root, window) = session.window();
    // The picture reaches the screen a moment after it is logged: look until it is there.
    let (shot1, (differs, colours)) = shot_until(&conn, window, |s| {
        let f = fractal_measure(&s.picture());
        ((0.03..0.97).contains(&f.0) && f.1 > 50, f)
    });
    shot1.save(&out.join("1-start.png"));
    let pic1 = shot1.picture();
    assert!(
        (0.03..0.97).contains(&differs) && colours > 50,
        "no fractal in the window: {:.1} % of the picture differs from its corner, {colours} colours (see {})",
        100.0 * differs,
        out.join("1-start.png").display()
    );

    // A drag across the picture orbits the camera.
    let centre = conn
        .translate_coordinates(
            window,
            root,
            (shot1.width / 2 + 170) as i16,
            (shot1.height / 2) as i16,
        )
        .unwrap()
        .reply()
        .unwrap();
    let (cx, cy) = (centre.dst_x, centre.dst_y);
    conn.set_input_focus(InputFocus::PARENT, window, x11rb::CURRENT_TIME)
        .unwrap();
    pointer_to(&conn, root, cx - 60, cy);
    std::thread::sleep(Duration::from_millis(100));
    conn.xtest_fake_input(4, 1, 0, root, 0, 0, 0).unwrap(); // ButtonPress 1
    conn.flush().unwrap();
    for step in 1..=12 {
        std::thread::sleep(Duration::from_millis(30));
        pointer_to(&conn, root, cx - 60 + step * 10, cy + step * 2);
    }
    conn.xtest_fake_input(5, 1, 0, root, 0, 0, 0).unwrap(); // ButtonRelease 1
    conn.flush().unwrap();
    let dragged = log.wait_for_full_frame(first);
    let (shot2, moved) = shot_until(&conn, window, |s| {
        let d = difference(&pic1, &s.picture());
        (d > 2.0, d)
    });
    shot2.save(&out.join("2-dragged.png"));
    assert!(
        moved > 2.0,
        "the drag did not change the picture (mean difference {moved:.2}); see {}",
        out.join("2-dragged.png").display()
    );

    // R resets the camera: the first view again.
    key(&conn, root, keycode(&conn, 0x72), Duration::from_millis(60));
    let reset = log.wait_for_full_frame(dragged);
    let (shot3, back) = shot_until(&conn, window, |s| {
        let d = difference(&pic1, &s.picture());
        (d < moved / 3.0, d)
    });
    shot3.save(&out.join("3-reset.png"));
    assert!(
        back < moved / 3.0,
        "R did not bring the first view back (difference {back:.2} vs {moved:.2} after the drag)"
    );

    // W flies forward: a change that is not saved; closing asks about it, Esc cancels.
    key(
        &conn,
        root,
        keycode(&conn, 0x77),
        Duration::from_millis(250),
    );
    let flown = log.wait_for_full_frame(reset);
    close_window(&conn, window);
    log.wait_for(
        "the unsaved-changes question",
        Duration::from_secs(20),
        |l| l.contains("unsaved changes: asking before closing"),
    );
    std::thread::sleep(Duration::from_millis(300));
    Shot::take(&conn, window).save(&out.join("4-unsaved-question.png"));
    key(
        &conn,
        root,
        keycode(&conn, 0xff1b),
        Duration::from_millis(60),
    );
    std::thread::sleep(Duration::from_millis(500));
    assert!(
        session.running(),
        "the viewer quit with unsaved changes without asking:\n{}",
        session.log.dump()
    );

    // Ctrl+S saves the flown camera to the scene's file.
    let ctrl = keycode(&conn, 0xffe3);
    conn.xtest_fake_input(2, ctrl, 0, root, 0, 0, 0).unwrap();
    key(&conn, root, keycode(&conn, 0x73), Duration::from_millis(60));
    conn.xtest_fake_input(3, ctrl, 0, root, 0, 0, 0).unwrap();
    conn.flush().unwrap();
    log.wait_for("the save", Duration::from_secs(20), |l| {
        l.contains("message: saved ") && l.ends_with("small.toml")
    });
    let saved = std::fs::read_to_string(&scene).unwrap();
    assert!(saved.contains("[camera]") && saved != SMALL, "{saved}");
    assert!(
        !saved.contains("eye = [0.0, 0.0, 3.0]"),
        "the saved camera is not the flown one:\n{saved}"
    );

    // Ctrl+Shift+C puts the scene's TOML, the very text just saved, on the clipboard.
    let shift = keycode(&conn, 0xffe1);
    conn.xtest_fake_input(2, ctrl, 0, root, 0, 0, 0).unwrap();
    conn.xtest_fake_input(2, shift, 0, root, 0, 0, 0).unwrap();
    key(&conn, root, keycode(&conn, 0x63), Duration::from_millis(60));
    conn.xtest_fake_input(3, shift, 0, root, 0, 0, 0).unwrap();
    conn.xtest_fake_input(3, ctrl, 0, root, 0, 0, 0).unwrap();
    conn.flush().unwrap();
    log.wait_for("the copy", Duration::from_secs(20), |l| {
        l.contains("message: scene TOML copied to the clipboard")
    });
    assert_eq!(
        clipboard_text(&conn, root),
        saved,
        "the clipboard holds the scene"
    );

    // Another flight, then close: asked again, N quits without saving.
    key(
        &conn,
        root,
        keycode(&conn, 0x77),
        Duration::from_millis(250),
    );
    log.wait_for_full_frame(flown);
    close_window(&conn, window);
    log.wait_for(
        "the second unsaved-changes question",
        Duration::from_secs(20),
        |l| l.contains("unsaved changes: asking before closing"),
    );
    std::thread::sleep(Duration::from_millis(300));
    key(&conn, root, keycode(&conn, 0x6e), Duration::from_millis(60));
    let status = session.wait_exit(Duration::from_secs(20));
    let log = session.log.dump();
    assert!(status.success(), "exit status {status}:\n{log}");
    assert!(log.contains("marcher-view: closing"), "{log}");
    assert_eq!(
        std::fs::read_to_string(&scene).unwrap(),
        saved,
        "N must not save"
    );
}

/// Whether a frame line is of the last pass of its request (`pass=N/N`).
fn last_pass(line: &str) -> bool {
    frame_request(line).is_some()
        && line
            .split(' ')
            .find_map(|w| w.strip_prefix("pass="))
            .and_then(|p| p.split_once('/'))
            .is_some_and(|(a, b)| a == b)
}

#[test]
fn the_viewer_exits_cleanly_when_another_client_destroys_its_window() {
    let expected =
        "marcher: view: the window was closed from outside (destroyed by another X11 client)";
    // Destroyed while the viewer still refines the picture and repaints, and once it is
    // idle: either way winit's next request about the window fails (`GetGeometry`,
    // `TranslateCoordinates`), where it panicked, and aborted in release builds.
    for idle in [false, true] {
        let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("view-destroyed");
        let _ = std::fs::remove_dir_all(&out);
        std::fs::create_dir_all(&out).unwrap();
        let scene = out.join("small.toml");
        std::fs::write(&scene, SMALL).unwrap();
        let Some(session) = Session::start(&out, &[scene.to_str().unwrap()]) else {
            return;
        };
        if idle {
            session
                .log
                .wait_for("the last pass", Duration::from_secs(90), last_pass);
            std::thread::sleep(Duration::from_millis(500));
        } else {
            session.log.wait_for_full_frame(0);
        }
        let (conn, _, window) = session.window();
        conn.destroy_window(window).unwrap();
        conn.flush().unwrap();
        let status = session.wait_exit(Duration::from_secs(20));
        let log = session.log.dump();
        let when = if idle { "once idle" } else { "while refining" };
        assert_eq!(
            status.code(),
            Some(1),
            "destroyed {when}: exit status {status}:\n{log}"
        );
        assert!(
            log.lines().any(|l| l == expected),
            "destroyed {when}: no message:\n{log}"
        );
        assert!(!log.contains("panicked"), "destroyed {when}:\n{log}");
    }
}

#[test]
fn view_without_a_display_fails_at_once_with_a_message() {
    let out = Command::new(env!("CARGO_BIN_EXE_marcher"))
        .args(["view"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("no X11 display"), "{err}");
}

#[test]
fn view_on_a_display_nobody_serves_fails_at_once_with_a_message() {
    let out = Command::new(env!("CARGO_BIN_EXE_marcher"))
        .args(["view"])
        .env("DISPLAY", ":4093")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("view: on display :4093: cannot open the window"),
        "{err}"
    );
}

#[test]
fn view_of_a_bad_scene_names_the_line_and_field() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("view-bad");
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "[march]\nmax_steps = 0\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_marcher"))
        .args(["view", bad.to_str().unwrap()])
        .env_remove("DISPLAY")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("bad.toml:2:") && err.contains("march.max_steps"),
        "{err}"
    );
}

#[test]
fn the_seeds_window_size_sizes_the_picture_and_an_unchanged_scene_closes_at_once() {
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("view-legacy");
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(
        out.join("Configuration.txt"),
        "Window: 1\nWindowSize: 200 150\n",
    )
    .unwrap();
    let Some(session) = Session::start(&out, &["Configuration.txt"]) else {
        return;
    };
    session.log.wait_for(
        "a full-resolution 200×150 picture",
        Duration::from_secs(90),
        |l| l.contains(" scale=1 size=200x150 "),
    );
    let (conn, _, window) = session.window();
    close_window(&conn, window);
    let status = session.wait_exit(Duration::from_secs(20));
    assert!(
        status.success(),
        "exit status {status}:\n{}",
        session.log.dump()
    );
    assert!(
        !session.log.dump().contains("unsaved"),
        "nothing was changed"
    );
}

#[test]
fn view_size_flags_are_checked() {
    let out = Command::new(env!("CARGO_BIN_EXE_marcher"))
        .args(["view", "--width", "0"])
        .env_remove("DISPLAY")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("--width: must be between 1 and"), "{err}");
}
