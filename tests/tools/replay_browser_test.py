"""Replay pages in a real browser (headless Chromium with software WebGL): the page loads with no
error, reports the frame and episode counts the file holds, draws a frame that is not blank with
the object where its recorded pose projects, and another frame differs; a 4-episode Close the Door
replay stays under 5 MB; bad input gives an error and writes no file. Videos (safehands render
--video) hold the frames the command reports.
   replay_browser_test.py SAFEHANDS_EXE"""
import json
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile

import matplotlib.image

EXE = sys.argv[1]
CHROMIUM = ["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync",
            "--enable-unsafe-swiftshader", "--use-angle=swiftshader", "--window-size=960,640",
            "--virtual-time-budget=8000"]
tmp = pathlib.Path(tempfile.mkdtemp())


def replay(*args):
    r = subprocess.run([EXE, "replay", *args], capture_output=True, text=True)
    return r.returncode, r.stdout + r.stderr


def status(page, fragment):
    out = subprocess.run(CHROMIUM + [f"--user-data-dir={tmp / 'profile-dom'}", "--dump-dom", f"file://{page}#{fragment}"],
                         capture_output=True, text=True, timeout=180).stdout
    m = re.search(r'<pre id="status">([^<]*)</pre>', out)
    assert m, "the page did not report its status"
    return json.loads(m.group(1))


def screenshot(page, fragment, name):
    png = tmp / name
    subprocess.run(CHROMIUM + [f"--user-data-dir={tmp / ('profile-' + name)}", f"--screenshot={png}",
                               f"file://{page}#{fragment}"], capture_output=True, timeout=180)
    return matplotlib.image.imread(str(png))


def check(ok, message):
    if not ok:
        sys.exit("FAILED: " + message)
    print("ok:", message)


# a 4-episode Close the Door replay: size and counts
door = tmp / "door.html"
rc, out = replay("--task", "close_door", "--policy", "random", "--episodes", "4", "--out", str(door))
check(rc == 0, "replay of close_door written: " + out.strip())
episodes, frames = map(int, re.search(r"(\d+) episodes, (\d+) frames", out).groups())
size = door.stat().st_size
check(size < 5e6, f"4 Close the Door episodes in {size / 1e6:.2f} MB (< 5 MB)")
s = status(door, "episode=2&step=100")
check(s["errors"] == [], f"no errors in the page ({s['errors']})")
check((s["frames"], s["episodes"]) == (frames, episodes), f"the page reports the file's {episodes} episodes and {frames} frames")
check(s["frame"] == 2 * 250 + 100, "episode 3, step 101 is frame 600")

# Hand Over: the egg where its pose projects; another frame differs
ho = tmp / "hand_over.html"
rc, out = replay("--task", "hand_over", "--policy", "random", "--episodes", "2", "--out", str(ho))
check(rc == 0, "replay of hand_over written")
s = status(ho, "episode=0&step=10&size=960x640")
check(s["errors"] == [], "no errors in the page")
first = screenshot(ho, "episode=0&step=10&size=960x640", "a.png")
check(first.std() > 0.02, f"the frame is not blank (pixel std {first.std():.3f})")
x, y = s["object_pixel"]
patch = first[max(0, y - 3):y + 4, max(0, x - 3):x + 4, :3].reshape(-1, 3)
orange = [(p[0] > 0.5 and p[0] > p[1] + 0.1 and p[1] > p[2] + 0.1) for p in patch]
check(any(orange), f"the egg's colour at its projected pixel ({x}, {y}): {patch.mean(axis=0).round(2)}")
later = screenshot(ho, "episode=0&step=60&size=960x640", "b.png")
check(abs(later - first).mean() > 1e-3, f"scrubbing to another frame changes the image ({abs(later - first).mean():.4f})")

# bad input: clear errors, no file
for args, what in [(["--run", str(tmp / "no-such-run")], "no-such-run"), (["--task", "juggle"], "juggle")]:
    out_file = tmp / "bad.html"
    rc, out = replay(*args, "--out", str(out_file))
    check(rc != 0 and what in out and not out_file.exists(), f"{args}: refused ({out.strip().splitlines()[-1]})")
run = tmp / "run"
subprocess.run([EXE, "train", "--task", "close_door", "--num-envs", "2", "--iterations", "1", "--set", "train.rollout=2",
                "--run-dir", str(run)], check=True, capture_output=True)
ckpt = run / "checkpoints" / "latest.ckpt"
data = bytearray(ckpt.read_bytes())
data[len(data) // 2] ^= 0xFF
ckpt.write_bytes(bytes(data))
rc, out = replay("--run", str(run), "--checkpoint", "latest", "--out", str(tmp / "bad.html"))
check(rc != 0 and "latest.ckpt" in out and not (tmp / "bad.html").exists(), f"a corrupt checkpoint is refused ({out.strip().splitlines()[-1]})")

# videos: one frame per --every control steps, a still of the recording; a bad extension or a run
# that is not there writes nothing
if shutil.which("ffmpeg"):
    gif = tmp / "door.gif"
    r = subprocess.run([EXE, "render", "--task", "close_door", "--policy", "random", "--every", "25", "--width", "96",
                        "--height", "64", "--video", str(gif)], capture_output=True, text=True)
    check(r.returncode == 0 and gif.exists(), "a GIF written: " + (r.stdout + r.stderr).strip())
    video_frames = int(re.search(r"(\d+) frames", r.stdout).group(1))
    probe = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries",
                            "stream=nb_read_frames,width,height", "-of", "json", str(gif)],
                           capture_output=True, text=True, check=True)
    stream = json.loads(probe.stdout)["streams"][0]
    check(int(stream["nb_read_frames"]) == video_frames and (stream["width"], stream["height"]) == (96, 64),
          f"the GIF holds {stream['nb_read_frames']} frames of 96 x 64 (the command reported {video_frames})")
    check(not list(tmp.glob("*.partial*")), "no partial file left behind")
    for args, what in [(["--task", "close_door", "--video", str(tmp / "bad.avi")], ".mp4 or .gif"),
                       (["--run", str(tmp / "no-such-run"), "--video", str(tmp / "bad.mp4")], "no-such-run")]:
        r = subprocess.run([EXE, "render", *args], capture_output=True, text=True)
        check(r.returncode != 0 and what in r.stderr and not list(tmp.glob("bad.*")),
              f"{args[-1]}: refused ({r.stderr.strip()})")
else:
    print("skipped: videos (ffmpeg is not installed)")
print("replay browser test passed")
