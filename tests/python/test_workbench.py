"""The workbench's endpoints (Starlette TestClient) and its security: the token, file names that
cannot leave the folder, upload size and type, two saves at once, and a server killed mid-save."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import cv2
import numpy as np
import pytest

pytest.importorskip("starlette")
httpx = pytest.importorskip("httpx2")
from starlette.testclient import TestClient  # noqa: E402

from genlfd.demos import load_demonstrations  # noqa: E402
from genlfd.workbench.app import create_app  # noqa: E402
from genlfd.workbench.results import expected_places  # noqa: E402
from genlfd.workbench.session import Workbench  # noqa: E402

from workbench_helpers import TEST_IMAGE_SIZE, THESIS, THESIS_CAMERA, teacher_waypoints, thesis_strokes  # noqa: E402

TOKEN = "test-token-0123456789"
H = {"X-Workbench-Token": TOKEN}


def client(bench, max_upload_mb=50):
    return TestClient(create_app(bench, TOKEN, max_upload_mb))


@pytest.fixture(scope="module")
def sim(tmp_path_factory):
    bench = Workbench(tmp_path_factory.mktemp("sim") / "demos", task="pick-and-place", image_size=TEST_IMAGE_SIZE,
                      seed=3)
    yield bench
    bench.close()


@pytest.fixture
def photos(tmp_path):
    bench = Workbench(tmp_path / "photos")
    yield bench
    bench.close()


def _env() -> dict:
    """The environment of a ``python -m genlfd`` child: the genlfd this test imported (the sources
    or the installed package)."""
    import genlfd

    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(Path(genlfd.__file__).parents[1]),
                                                         os.environ.get("PYTHONPATH", "")])}


def upload(c, path: Path, name=None):
    return c.post("/api/photos", content=path.read_bytes(), headers={**H, "X-Filename": name or path.name})


# --- the token -------------------------------------------------------------------------------------
@pytest.mark.parametrize("path", ["/", "/api/state", "/static/app.js", "/api/sim/image", "/api/export/task.model",
                                  "/api/demos/1/image", "/nowhere"])
def test_requests_without_the_token_are_refused(photos, path):
    c = client(photos)
    assert c.get(path).status_code == 403
    assert c.get(path, params={"token": "wrong"}).status_code == 403
    assert c.get(path, headers={"X-Workbench-Token": TOKEN[:-1]}).status_code == 403
    assert c.post(path).status_code == 403


def test_the_token_in_the_url_header_or_cookie_is_accepted(photos):
    c = client(photos)
    page = c.get("/", params={"token": TOKEN})
    assert page.status_code == 200 and "genlfd workbench" in page.text
    assert "SameSite=Strict" in page.headers["set-cookie"] and "HttpOnly" in page.headers["set-cookie"]
    assert c.get("/api/state").status_code == 200  # the cookie the page set
    fresh = client(photos)
    assert fresh.get("/api/state", headers=H).json()["folder"] == str(photos.folder)
    assert fresh.get("/static/app.js", params={"token": TOKEN}).headers["content-type"].startswith("text/javascript")


# --- files inside the folder only ------------------------------------------------------------------
@pytest.mark.parametrize("path", ["/static/../session.py", "/static/..%2fsession.py", "/static/%2e%2e/app.py",
                                  "/static/style.css%00.js", "/static//etc/passwd", "/api/export/..%2f..%2fetc%2fpasswd",
                                  "/api/export/%2Fetc%2Fpasswd", "/api/photos/..%2f..%2fetc%2fpasswd",
                                  "/api/demos/..%2f1/image", "/api/training/..%2f1.png", "/api/test/..%2fbefore.png"])
def test_no_request_reads_outside_the_folder(photos, path):
    r = client(photos).get(path, headers=H)
    assert r.status_code in (400, 404), (path, r.status_code)
    assert b"root:" not in r.content and b"def " not in r.content


def _folder_naming(folder: Path, image_name: str) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "task.json").write_text(json.dumps({"format": "genlfd-demos/1", "name": "x", "demonstrations": [
        {"index": 1, "image": image_name, "path": "demo_1.csv"}]}))


@pytest.mark.parametrize("name", ["../secret.jpg", "/etc/passwd", "sub/../../secret.jpg", "link.jpg"])
def test_an_image_named_outside_the_folder_is_refused(tmp_path, name):
    secret = tmp_path / "secret.jpg"
    secret.write_bytes(b"secret bytes")
    folder = tmp_path / "demos"
    _folder_naming(folder, name)
    os.symlink(secret, folder / "link.jpg")
    bench = Workbench(folder)
    r = client(bench).get("/api/demos/1/image", headers=H)
    assert r.status_code == 400 and b"secret bytes" not in r.content
    assert "outside the folder" in r.json()["error"] or "plain name" in r.json()["error"]
    listing = client(bench).get("/api/state", headers=H).json()["listing"]
    assert listing["error"]  # the folder's own problem, shown rather than crashing the page


def test_a_symlinked_folder_file_is_not_written_through(photos, tmp_path):
    """Saving replaces a planted symbolic link by a file; it never writes where the link points."""
    outside = tmp_path / "outside.jpg"
    outside.write_bytes(b"keep")
    photos.folder.mkdir(parents=True, exist_ok=True)
    os.symlink(outside, photos.folder / "demo_1.jpg")
    c = client(photos)
    pid = upload(c, THESIS / "demo_1.jpg").json()["id"]
    r = c.post(f"/api/photos/{pid}/save", json={"points": [[100, 100], [400, 600]], "camera": THESIS_CAMERA},
               headers=H)
    assert r.status_code == 200, r.text
    assert outside.read_bytes() == b"keep"
    assert not (photos.folder / "demo_1.jpg").is_symlink()


# --- uploads ----------------------------------------------------------------------------------------
def test_a_too_large_upload_gets_a_clear_message(photos):
    c = client(photos, max_upload_mb=0.05)
    r = upload(c, THESIS / "demo_1.jpg")  # 167 kB
    assert r.status_code == 413
    assert "0.05 MB" in r.json()["error"] and "--max-upload-mb" in r.json()["error"]


def test_a_text_file_named_jpg_is_refused(photos, tmp_path):
    fake = tmp_path / "photo.jpg"
    fake.write_text("this is not an image\n" * 20)
    r = upload(client(photos), fake)
    assert r.status_code == 415
    assert "photo.jpg" in r.json()["error"] and "not an image" in r.json()["error"]
    empty = tmp_path / "empty.png"
    empty.write_bytes(b"")
    assert upload(client(photos), empty).status_code == 415


def test_a_photo_that_would_decode_to_gigabytes_is_refused_unread(photos, tmp_path):
    import struct
    import zlib

    bomb = tmp_path / "bomb.png"  # a valid header claiming 100000 x 100000 pixels
    ihdr = struct.pack(">IIBBBBB", 100_000, 100_000, 8, 2, 0, 0, 0)
    bomb.write_bytes(b"\x89PNG\r\n\x1a\n" + struct.pack(">I", 13) + b"IHDR" + ihdr
                     + struct.pack(">I", zlib.crc32(b"IHDR" + ihdr)))
    r = upload(client(photos), bomb)
    assert r.status_code == 413 and "100000 x 100000 pixels" in r.json()["error"]
    gif = tmp_path / "anim.jpg"
    gif.write_bytes(b"GIF89a" + bytes(100))
    r = upload(client(photos), gif)
    assert r.status_code == 415 and "JPEG or PNG" in r.json()["error"]
    png = tmp_path / "small.png"
    cv2.imwrite(str(png), np.zeros((30, 40, 3), np.uint8))
    assert upload(client(photos), png).json()["width"] == 40


def test_bad_json_and_bad_values_get_messages(photos, sim):
    c = client(sim)
    assert c.post("/api/sim/pick", content=b"{nope", headers=H).status_code == 400
    r = c.post("/api/sim/pick", json={"u": 5000, "v": 10}, headers=H)
    assert r.status_code == 400 and "outside" in r.json()["error"]
    r = c.post("/api/sim/preview", json={"waypoints": [{"u": 10, "v": 10, "z": 0.1, "g": 0}]}, headers=H)
    assert r.status_code == 400 and "at least 2 waypoints" in r.json()["error"]
    r = c.post("/api/sim/save", json={"waypoints": "x"}, headers=H)
    assert r.status_code == 400
    r = client(photos).post("/api/sim/shuffle", headers=H)
    assert r.status_code == 400 and "--task" in r.json()["error"]
    r = client(photos).post("/api/photos/abc/save", json={"points": [[1, 1], [2, 2]], "camera": THESIS_CAMERA},
                            headers=H)
    assert r.status_code == 400 and "upload it again" in r.json()["error"]


# --- photos -----------------------------------------------------------------------------------------
def test_photos_make_a_two_d_folder(photos):
    c = client(photos)
    for image, stroke in thesis_strokes()[:3]:
        up = upload(c, image).json()
        assert (up["width"], up["height"]) == (912, 1216)
        assert c.get(f"/api/photos/{up['id']}", headers=H).headers["content-type"] == "image/jpeg"
        r = c.post(f"/api/photos/{up['id']}/save", json={"points": stroke, "camera": THESIS_CAMERA, "name": "cubes"},
                   headers=H)
        assert r.status_code == 200, r.text
    ds = load_demonstrations(photos.folder)
    assert ds.name == "cubes" and len(ds) == 3 and ds.camera.type == "downward-ideal"
    assert np.all(ds.paths[0][:, 4] == 0) and np.ptp(ds.paths[0][:, 3]) == 0
    assert ds.metadata["workbench"]["two_d"] is True
    state = c.get("/api/state", headers=H).json()["listing"]
    assert [d["index"] for d in state["demos"]] == [1, 2, 3] and state["two_d"]
    assert c.get("/api/demos/2/image", headers=H).content == (photos.folder / "demo_2.jpg").read_bytes()
    # A calibration for another image size is refused, naming both sizes.
    pid = upload(c, THESIS / "demo_4.jpg").json()["id"]
    cam = {"type": "pinhole", "fx": 900, "fy": 900, "cx": 320, "cy": 240, "width": 640, "height": 480,
           "rotation": [[0, -1, 0], [-1, 0, 0], [0, 0, -1]], "position": [0, 0, 1], "plane_z": 0}
    r = c.post(f"/api/photos/{pid}/save", json={"points": [[1, 1], [50, 50]], "camera": cam}, headers=H)
    assert r.status_code == 400 and "640 x 480" in r.json()["error"] and "912 x 1216" in r.json()["error"]


def test_two_saves_at_once_both_land(photos):
    c = client(photos)
    strokes = thesis_strokes()[:4]
    ids = [upload(c, image).json()["id"] for image, _ in strokes]
    results = [None] * len(ids)

    def save(k):
        results[k] = client(photos).post(f"/api/photos/{ids[k]}/save",
                                         json={"points": strokes[k][1], "camera": THESIS_CAMERA}, headers=H)

    threads = [threading.Thread(target=save, args=(k,)) for k in range(len(ids))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(r.status_code == 200 for r in results), [r.text for r in results]
    assert sorted(r.json()["index"] for r in results) == [1, 2, 3, 4]
    assert len(load_demonstrations(photos.folder)) == 4


def test_a_folder_of_another_camera_refuses_with_its_message(sim, tmp_path):
    bench = Workbench(sim.folder.parent / "mixed")
    c = client(bench)
    pid = upload(c, THESIS / "demo_1.jpg").json()["id"]
    assert c.post(f"/api/photos/{pid}/save", json={"points": [[1, 1], [99, 99]], "camera": THESIS_CAMERA},
                  headers=H).status_code == 200
    pid = upload(c, THESIS / "demo_2.jpg").json()["id"]
    other = {"type": "simple", "height_m": 0.5, "view_angle_deg": 60}
    r = c.post(f"/api/photos/{pid}/save", json={"points": [[1, 1], [99, 99]], "camera": other}, headers=H)
    assert r.status_code == 400 and "camera" in r.json()["error"]


# --- the simulator: record, train, test, export ------------------------------------------------------
def test_record_train_test_export_in_the_simulator(sim):
    c = client(sim)
    assert c.get("/api/export/task.model", headers=H).status_code == 400  # nothing trained yet
    r = c.get("/api/export/path.csv", headers=H)
    assert r.status_code == 400 and "test a scene first" in r.json()["error"]
    for k in range(5):
        wps = teacher_waypoints(sim)
        p = c.post("/api/sim/pick", json={"u": wps[0]["u"], "v": wps[0]["v"]}, headers=H).json()
        assert abs(p["x"] - sim.workcell.poses["cube"].x) < 0.01 and abs(p["z"] - 0.05) < 0.01  # the cube's top
        pre = c.post("/api/sim/preview", json={"waypoints": wps}, headers=H).json()
        assert pre["samples"] == 200 and len(pre["pixels"]) == 200 and max(pre["gripper"]) == 1
        r = c.post("/api/sim/save", json={"waypoints": wps}, headers=H)
        assert r.status_code == 200 and r.json()["index"] == k + 1, r.text
        version = sim.workcell.version
        state = c.post("/api/sim/shuffle", headers=H).json()
        assert state["sim"]["version"] == version + 1
    assert c.get("/api/sim/image", headers=H).content[:2] == b"\xff\xd8"
    ds = load_demonstrations(sim.folder)
    assert len(ds) == 5 and ds.depth[0] is not None and set(ds.known_frames) == {"cube", "box"}
    assert c.post("/api/train", headers=H).status_code == 200
    assert c.post("/api/train", headers=H).status_code == 409  # one job at a time
    job = sim.jobs.wait(300)
    assert job["state"] == "done", job
    state = c.get("/api/state", headers=H).json()
    words = " ".join(state["training"]["explanation"])
    assert "Trained on 5 demonstrations" in words and "orientation" in words
    assert state["training"]["pictures"] == [1, 2, 3, 4, 5]
    assert c.get("/api/training/1.png", headers=H).content[:4] == b"\x89PNG"
    assert c.get("/api/training/9.png", headers=H).status_code == 400
    assert (sim.folder / "task.model").is_file()
    assert c.post("/api/test/sim", headers=H).status_code == 200
    job = sim.jobs.wait(300)
    assert job["state"] == "done", job
    test = c.get("/api/state", headers=H).json()["test"]
    assert test["success"], test["words"]
    assert test["pictures"] == ["before", "after"] and test["has_path"]
    assert c.get("/api/test/before.png", headers=H).content[:4] == b"\x89PNG"
    assert test["film"] == 8  # the arm filmed while it executed (240 samples, one picture every 30)
    assert c.get(f"/api/test/film/{test['film'] - 1}.jpg", headers=H).content[:2] == b"\xff\xd8"
    assert c.get(f"/api/test/film/{test['film']}.jpg", headers=H).status_code == 400
    model = c.get("/api/export/task.model", headers=H)
    assert model.content == (sim.folder / "task.model").read_bytes()
    assert 'filename="task.model"' in model.headers["content-disposition"]
    csv = c.get("/api/export/path.csv", headers=H).text.splitlines()
    assert csv[0].startswith("t [s],x [m],y [m],z [m],g [0 open .. 1 closed]") and len(csv) == 201
    js = c.get("/api/export/path.json", headers=H).json()
    assert js["units"]["x"] == "m" and len(js["path"]) == 200 and js["success"] is True
    assert c.get("/api/export/secrets.txt", headers=H).status_code == 404


def test_a_photo_test_without_the_object_says_what_is_missing(sim, tmp_path):
    """A photo from another camera size is refused by name; a blank one names the frame not found."""
    if sim.model is None:
        pytest.skip("needs the model trained by test_record_train_test_export_in_the_simulator")
    c = client(sim)
    pid = upload(c, THESIS / "demo_1.jpg").json()["id"]
    r = c.post(f"/api/test/photo/{pid}", headers=H)
    assert r.status_code == 400 and "640 x 480" in r.json()["error"]
    blank = tmp_path / "blank.png"
    cv2.imwrite(str(blank), np.full((TEST_IMAGE_SIZE[1], TEST_IMAGE_SIZE[0], 3), 128, np.uint8))
    pid = upload(c, blank).json()["id"]
    r = c.post(f"/api/test/photo/{pid}", headers=H)
    assert r.status_code == 200
    assert not r.json()["success"] and r.json()["words"].startswith("Not found")
    group = next(f for f in sim.model.frames if f.kind == "group")
    marked = expected_places(sim.model, f"object not found: group {group.group} (lead frame 3) ... [model frames: all]")
    assert [name for name, _ in marked] == [group.name]  # the place training saw it is marked


def test_the_arm_is_shown_at_a_point_and_goes_back_home(sim):
    c = client(sim)
    wps = teacher_waypoints(sim)
    home = sim.workcell.scene.tcp_position()
    r = c.post("/api/sim/arm", json={"waypoints": wps, "point": 1}, headers=H)
    assert r.status_code == 200 and r.headers["content-type"] == "image/jpeg"
    shown = cv2.imdecode(np.frombuffer(r.content, np.uint8), cv2.IMREAD_COLOR)
    assert shown.shape == (TEST_IMAGE_SIZE[1], TEST_IMAGE_SIZE[0], 3)
    assert np.abs(shown.astype(int) - sim.workcell.observation.bgr.astype(int)).mean() > 1  # the arm moved into view
    assert np.allclose(sim.workcell.scene.tcp_position(), home, atol=1e-6)
    far = [dict(wps[0], z=0.9)]
    r = c.post("/api/sim/arm", json={"waypoints": far, "point": 0}, headers=H)
    assert r.status_code == 400 and "cannot get to point 1" in r.json()["error"]
    assert c.post("/api/sim/arm", json={"waypoints": wps, "point": 7}, headers=H).status_code == 400


def test_a_training_refusal_is_shown_with_its_message(photos):
    c = client(photos)
    assert c.post("/api/train", headers=H).status_code == 200
    job = photos.jobs.wait(60)
    assert job["state"] == "failed" and "save at least 2 demonstrations" in job["message"]
    image, stroke = thesis_strokes()[0]
    pid = upload(c, image).json()["id"]
    c.post(f"/api/photos/{pid}/save", json={"points": stroke, "camera": THESIS_CAMERA}, headers=H)
    pid = upload(c, image).json()["id"]
    c.post(f"/api/photos/{pid}/save", json={"points": stroke, "camera": THESIS_CAMERA}, headers=H)
    c.post("/api/train", headers=H)
    job = c.get("/api/job", headers=H).json()
    job = photos.jobs.wait(120)
    assert job["state"] == "failed" and job["message"].startswith("InvalidInput: ")  # the pipeline's own words
    assert c.get("/api/state", headers=H).json()["trained"] is False


# --- a server killed at any moment ------------------------------------------------------------------
def test_killing_the_server_loses_no_saved_demonstration(tmp_path):
    folder = tmp_path / "demos"
    env = _env()
    strokes = thesis_strokes()
    for kill_after in (0.0, 0.35, 0.8):
        proc = subprocess.Popen([sys.executable, "-m", "genlfd", "workbench", str(folder), "--port", "0"],
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, env=env)
        try:
            first = proc.stdout.readline().strip()
            assert first.startswith("workbench: http://127.0.0.1:") and "?token=" in first
            base, token = first.split(" ", 1)[1].split("/?token=")
            saved = []
            with httpx.Client(base_url=base, headers={"X-Workbench-Token": token}, timeout=30) as http:
                ids = [http.post("/api/photos", content=p.read_bytes()).json()["id"] for p, _ in strokes[:3]]
                stop = time.monotonic() + kill_after
                for pid, (_, stroke) in zip(ids, strokes):
                    r = http.post(f"/api/photos/{pid}/save", json={"points": stroke, "camera": THESIS_CAMERA})
                    assert r.status_code == 200, r.text
                    saved.append(r.json()["index"])
                    if time.monotonic() > stop:
                        break
                # One more save in flight when the kill lands.
                pid = http.post("/api/photos", content=strokes[3][0].read_bytes()).json()["id"]
                threading.Thread(target=lambda: _quietly(http.post, f"/api/photos/{pid}/save",
                                                         json={"points": strokes[3][1], "camera": THESIS_CAMERA}),
                                 daemon=True).start()
                time.sleep(0.02)
        finally:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait(10)
        ds = load_demonstrations(folder)
        assert set(saved) <= set(ds.indices), (saved, ds.indices)


def _quietly(fn, *args, **kwargs):
    try:
        fn(*args, **kwargs)
    except Exception:
        pass


def test_the_cli_refuses_bad_input_in_one_line(tmp_path):
    env = _env()
    run = subprocess.run([sys.executable, "-m", "genlfd", "workbench", str(tmp_path), "--task", "nope", "--port", "0"],
                         capture_output=True, text=True, env=env, timeout=60)
    assert run.returncode == 2 and "unknown task 'nope'" in run.stderr and len(run.stderr.strip().splitlines()) == 1
    f = tmp_path / "file"
    f.write_text("x")
    run = subprocess.run([sys.executable, "-m", "genlfd", "workbench", str(f), "--port", "0"],
                         capture_output=True, text=True, env=env, timeout=60)
    assert run.returncode == 2 and "is a file" in run.stderr


def test_static_files_are_in_the_package():
    from importlib import resources

    for name in ("index.html", "app.js", "style.css"):
        assert resources.files("genlfd.workbench").joinpath("static", name).is_file()
