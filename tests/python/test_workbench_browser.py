"""The workbench end to end in a real headless browser (Debian's chromium through
/usr/bin/chromedriver, driven by selenium; nothing is downloaded, Selenium Manager is never run).

One test records five demonstrations in the simulated workcell by clicking on the camera image,
trains, tests a new scene and checks the robot's outcome; one builds a task from uploaded photos.
Screenshots of each step go to build/workbench-screenshots/<test>/ (the path is printed).
"""

from __future__ import annotations

import shutil
import threading
import time
from pathlib import Path

import pytest

pytest.importorskip("starlette")
pytest.importorskip("uvicorn")
selenium = pytest.importorskip("selenium")

from selenium import webdriver  # noqa: E402
from selenium.webdriver.common.action_chains import ActionChains  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402
from selenium.webdriver.common.keys import Keys  # noqa: E402
from selenium.webdriver.support.ui import Select, WebDriverWait  # noqa: E402

from genlfd.demos import load_demonstrations  # noqa: E402
from genlfd.workbench.session import Workbench  # noqa: E402

from workbench_helpers import ROOT, THESIS, THESIS_CAMERA, teacher_waypoints, thesis_strokes  # noqa: E402

CHROMIUM, CHROMEDRIVER = Path("/usr/bin/chromium"), Path("/usr/bin/chromedriver")
pytestmark = pytest.mark.skipif(not (CHROMIUM.exists() and CHROMEDRIVER.exists()),
                                reason="needs Debian's chromium and chromium-driver (scripts/setup.sh installs them)")
SHOTS = ROOT / "build" / "workbench-screenshots"
TOKEN = "browser-test-token-0123456789"


class Served:
    """A workbench served by uvicorn in a thread on a free port (the test reads its state)."""

    def __init__(self, bench):
        import uvicorn

        from genlfd.workbench.app import create_app
        from genlfd.workbench.server import bind, url

        self.bench = bench
        self.sock = bind(0)
        self.url = url(self.sock, TOKEN)
        self.server = uvicorn.Server(uvicorn.Config(create_app(bench, TOKEN), log_level="warning"))
        self.thread = threading.Thread(target=self.server.run, kwargs={"sockets": [self.sock]}, daemon=True)
        self.thread.start()
        deadline = time.monotonic() + 20
        while not self.server.started and time.monotonic() < deadline:
            time.sleep(0.05)

    def stop(self):
        self.server.should_exit = True
        self.thread.join(10)
        self.sock.close()
        self.bench.close()


@pytest.fixture
def browser(monkeypatch):
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common import selenium_manager

    def refuse(*args, **kwargs):
        raise AssertionError("Selenium Manager must not run: the tests use Debian's chromium and chromedriver")

    monkeypatch.setattr(selenium_manager.SeleniumManager, "binary_paths", refuse)
    options = webdriver.ChromeOptions()
    options.binary_location = str(CHROMIUM)
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1280,800",
                "--disable-extensions", "--no-first-run"):
        options.add_argument(arg)
    driver = webdriver.Chrome(service=Service(executable_path=str(CHROMEDRIVER)), options=options)
    driver.set_window_size(1280, 800)
    yield driver
    driver.quit()


class Shots:
    def __init__(self, driver, name: str):
        self.driver, self.n = driver, 0
        self.folder = SHOTS / name
        shutil.rmtree(self.folder, ignore_errors=True)
        self.folder.mkdir(parents=True)
        print(f"\nscreenshots: {self.folder}")

    def __call__(self, step: str, focus: str = "") -> Path:
        """Save the window; ``focus``: the id of an element scrolled to the top first."""
        if focus:
            self.driver.execute_script("document.getElementById(arguments[0]).scrollIntoView({block: 'start'})", focus)
        self.n += 1
        path = self.folder / f"{self.n:02d}-{step}.png"
        self.driver.save_screenshot(str(path))
        return path


def wait(driver, condition, timeout=30.0, what="the page"):
    return WebDriverWait(driver, timeout, poll_frequency=0.1).until(lambda d: condition(d), f"waiting for {what}")


def text(driver, element_id: str) -> str:
    return driver.find_element(By.ID, element_id).text


def visible(driver, element_id: str) -> bool:
    return driver.find_element(By.ID, element_id).is_displayed()


def loaded(driver, css: str) -> int:
    """How many images matching ``css`` have loaded."""
    return driver.execute_script(
        "return [...document.querySelectorAll(arguments[0])].filter(i => i.complete && i.naturalWidth > 0).length", css)


def click_pixel(driver, canvas, u: float, v: float) -> None:
    """Click the canvas where image pixel (u, v) is shown, whatever the display scale."""
    driver.execute_script("arguments[0].scrollIntoView({block: 'center'})", canvas)
    w, h, cw, ch = driver.execute_script(
        "const r = arguments[0].getBoundingClientRect(); return [r.width, r.height, arguments[0].width, arguments[0].height]",
        canvas)
    dx, dy = round(u * w / cw - w / 2), round(v * h / ch - h / 2)
    ActionChains(driver).move_to_element_with_offset(canvas, dx, dy).click().perform()


def drag_pixel(driver, canvas, start, end) -> None:
    driver.execute_script("arguments[0].scrollIntoView({block: 'center'})", canvas)
    w, h, cw, ch = driver.execute_script(
        "const r = arguments[0].getBoundingClientRect(); return [r.width, r.height, arguments[0].width, arguments[0].height]",
        canvas)
    off = [(round(u * w / cw - w / 2), round(v * h / ch - h / 2)) for u, v in (start, end)]
    (ActionChains(driver).move_to_element_with_offset(canvas, *off[0]).click_and_hold()
     .move_to_element_with_offset(canvas, *off[1]).release().perform())


def assert_overlaid(driver, image_id: str, canvas_id: str) -> None:
    """The drawing canvas lies exactly over the image it annotates."""
    a, b = (driver.execute_script("const r = document.getElementById(arguments[0]).getBoundingClientRect();"
                                  "return [r.left, r.top, r.width, r.height]", i) for i in (image_id, canvas_id))
    assert all(abs(x - y) <= 1 for x, y in zip(a, b)), (image_id, a, canvas_id, b)


def type_into(element, value: str) -> None:
    element.send_keys(Keys.CONTROL, "a")
    element.send_keys(value, Keys.TAB)


def rows(driver):
    return driver.find_elements(By.CSS_SELECTOR, "#waypoints tbody tr")


def check_narrow(driver, shots, step: str) -> None:
    """The page at 390 px wide: no sideways scrolling, every tab reachable."""
    driver.set_window_size(390, 844)
    time.sleep(0.3)
    width = driver.execute_script("return document.documentElement.scrollWidth")
    assert width <= 392, f"the page is {width} px wide at a 390 px window"
    for tab in ("record", "photos", "train", "test", "export"):
        assert visible(driver, f"tab-{tab}")
    shots(step)
    driver.set_window_size(1280, 800)
    time.sleep(0.3)


def test_record_train_and_test_in_the_simulator(browser, tmp_path):
    # The default camera (960x720), shown scaled down: clicks map through the display scale.
    served = Served(Workbench(tmp_path / "demos", task="pick-and-place", seed=5))
    d, bench = browser, served.bench
    shots = Shots(d, "simulator")
    try:
        d.get(served.url)
        wait(d, lambda d: loaded(d, "#scene-img") == 1, what="the camera image")
        assert "genlfd workbench" in d.title and visible(d, "scene-canvas") and visible(d, "btn-save")
        assert_overlaid(d, "scene-img", "scene-canvas")
        shots("record-empty")
        canvas = d.find_element(By.ID, "scene-canvas")
        for k in range(5):
            wps = teacher_waypoints(bench)
            for i, w in enumerate(wps):
                click_pixel(d, canvas, w["u"], w["v"])
                wait(d, lambda d: len(rows(d)) == i + 1, what=f"waypoint {i + 1}")
            if k == 0:  # a stray click, dragged and then undone twice: the four points remain
                click_pixel(d, canvas, 100, 100)
                wait(d, lambda d: len(rows(d)) == 5, what="the stray waypoint")
                drag_pixel(d, canvas, (100, 100), (160, 140))
                time.sleep(0.3)
                d.find_element(By.ID, "btn-undo").click()
                d.find_element(By.ID, "btn-undo").click()
                wait(d, lambda d: len(rows(d)) == 4, what="undo")
            for row, w in zip(rows(d), wps):
                type_into(row.find_element(By.CSS_SELECTOR, ".wp-height"), f"{w['z'] * 100:.1f}")
                Select(row.find_element(By.CSS_SELECTOR, ".wp-grip")).select_by_visible_text(
                    "closed" if w["g"] else "open")
            time.sleep(0.4)  # the preview follows the last change
            if k == 0:
                shots("record-waypoints-and-preview", "record-sim")
                rows(d)[1].find_element(By.CSS_SELECTOR, ".wp-arm").click()
                wait(d, lambda d: visible(d, "arm-note") and loaded(d, "#scene-img") == 1, what="the arm render")
                shots("record-arm-at-the-grasp", "record-sim")
                d.find_element(By.ID, "btn-camera").click()
                wait(d, lambda d: not visible(d, "arm-note") and loaded(d, "#scene-img") == 1, what="the camera")
            d.find_element(By.ID, "btn-save").click()
            wait(d, lambda d: f"Saved demonstration {k + 1}" in text(d, "record-msg"), what=f"save {k + 1}")
            version = bench.workcell.version
            d.find_element(By.ID, "btn-shuffle").click()
            wait(d, lambda d: bench.workcell.version > version and f"v={bench.workcell.version}"
                 in d.find_element(By.ID, "scene-img").get_attribute("src") and loaded(d, "#scene-img") == 1,
                 what="the shuffled scene")
        wait(d, lambda d: loaded(d, "#demo-list img") == 5, what="the saved demonstrations")
        assert text(d, "demo-count") == "5 saved"
        ds = load_demonstrations(bench.folder)
        assert len(ds) == 5 and ds.training == [1, 2, 3, 4, 5]
        shots("record-five-saved")
        check_narrow(d, shots, "record-390px")

        d.find_element(By.ID, "tab-train").click()
        d.find_element(By.ID, "btn-train").click()
        wait(d, lambda d: visible(d, "train-progress") or visible(d, "train-result"), what="training to start")
        if visible(d, "train-progress"):
            assert "training" in text(d, "train-stage")
            shots("train-progress")
        wait(d, lambda d: visible(d, "train-result"), timeout=180, what="training")
        wait(d, lambda d: loaded(d, "#train-pictures img") == 5, what="the training pictures")
        words = text(d, "train-words")
        assert "Trained on 5 demonstrations" in words and "The robot will watch" in words
        assert "orientation" in words and "off by" in words
        shots("train-result", "train-result")
        shots("train-pictures", "train-pictures")
        check_narrow(d, shots, "train-390px")

        d.find_element(By.ID, "tab-test").click()
        wait(d, lambda d: loaded(d, "#test-scene-img") == 1, what="the test scene")
        shots("test-new-scene")
        d.find_element(By.ID, "btn-test-sim").click()
        wait(d, lambda d: text(d, "test-words") != "", timeout=180, what="the robot's test")
        wait(d, lambda d: loaded(d, "#test-pictures img") == 3, what="the test pictures and the arm's film")
        assert visible(d, "test-film")
        shots("test-outcome", "test-words")
        assert text(d, "test-words").startswith("Success"), text(d, "test-words")
        assert "ok" in d.find_element(By.ID, "test-words").get_attribute("class")

        d.find_element(By.ID, "tab-export").click()
        for link, kind in (("export-model", ""), ("export-csv", "t [s]"), ("export-json", '"units"')):
            href = d.find_element(By.ID, link).get_attribute("href")
            status, body = d.execute_async_script(
                "fetch(arguments[0]).then(r => r.text().then(t => arguments[1]([r.status, t.slice(0, 200)])))", href)
            assert status == 200 and kind in body, (link, status, body)
        shots("export")
    finally:
        served.stop()


def test_build_a_task_from_uploaded_photos(browser, tmp_path):
    served = Served(Workbench(tmp_path / "photos"))
    d = browser
    shots = Shots(d, "photos")
    try:
        d.get(served.url)
        # no workcell: the record tab says where to go (once the page has asked the server)
        wait(d, lambda d: visible(d, "record-nosim"), what="the note that the workcell is off")
        d.find_element(By.ID, "tab-photos").click()
        cam = THESIS_CAMERA
        type_into(d.find_element(By.ID, "cam-height"), str(cam["height_m"]))
        type_into(d.find_element(By.ID, "cam-angle"), str(cam["view_angle_deg"]))
        # A text file named .jpg gets a clear message and is not kept.
        fake = tmp_path / "notes.jpg"
        fake.write_text("not a photo\n")
        d.find_element(By.ID, "photo-files").send_keys(str(fake))
        wait(d, lambda d: "not an image" in text(d, "photo-msg"), what="the refusal")
        assert text(d, "photo-msg").count("notes.jpg") == 1 and not visible(d, "photo-img")
        shots("photo-refused")
        strokes = thesis_strokes()[:5]
        d.find_element(By.ID, "photo-files").send_keys("\n".join(str(p) for p, _ in strokes))
        wait(d, lambda d: text(d, "photo-count").startswith("5 photo(s) waiting"), what="the uploads")
        canvas = d.find_element(By.ID, "photo-canvas")
        for k, (_, stroke) in enumerate(strokes):
            wait(d, lambda d: loaded(d, "#photo-img") == 1, what=f"photo {k + 1}")
            assert_overlaid(d, "photo-img", "photo-canvas")
            for u, v in stroke:
                click_pixel(d, canvas, u, v)
            if k == 0:
                shots("photo-path-drawn")
            d.find_element(By.ID, "photo-save").click()
            wait(d, lambda d: f"Saved demonstration {k + 1}" in text(d, "photo-msg"), what=f"save {k + 1}")
        ds = load_demonstrations(served.bench.folder)
        assert len(ds) == 5 and ds.metadata["workbench"]["two_d"]
        d.find_element(By.ID, "tab-record").click()
        wait(d, lambda d: loaded(d, "#demo-list img") == 5, what="the saved demonstrations")
        shots("photos-saved")

        d.find_element(By.ID, "tab-train").click()
        d.find_element(By.ID, "btn-train").click()
        wait(d, lambda d: visible(d, "train-result") or "error" in d.find_element(By.ID, "train-msg")
             .get_attribute("class"), timeout=180, what="training")
        shots("train-outcome", "train")
        if not visible(d, "train-result"):
            # The pipeline may refuse 2-D paths; its message must be shown as it is.
            message = text(d, "train-msg")
            print(f"training on the photo folder was refused: {message}")
            assert message.startswith("Training failed:") and len(message) > 20
            return
        n = len(served.bench.summary["training"])  # an inconsistent demonstration may be left out
        wait(d, lambda d: loaded(d, "#train-pictures img") == n, what="the training pictures")
        assert "Trained on" in text(d, "train-words")
        shots("train-pictures", "train-pictures")
        print("training on the photo folder: " + text(d, "train-words").replace("\n", " | "))

        d.find_element(By.ID, "tab-test").click()
        assert not visible(d, "test-sim")
        d.find_element(By.ID, "test-photo-file").send_keys(str(THESIS / "demo_6.jpg"))
        wait(d, lambda d: text(d, "test-words") != "", timeout=60, what="the photo test")
        wait(d, lambda d: loaded(d, "#test-pictures img") == 1, what="the photo test picture")
        shots("test-photo", "test-words")
        assert text(d, "test-words").startswith(("Found", "Not found"))
        check_narrow(d, shots, "test-390px")
    finally:
        served.stop()
