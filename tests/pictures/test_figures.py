from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

import pytest

from knotloom.cli import main

ARTIFACTS = Path(__file__).resolve().parents[2] / "test-artifacts"


@pytest.fixture(scope="module")
def planned(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("plans") / "double-coin"
    assert main(["plan", "double-coin", "--out", str(out), "--pictures", "all"]) == 0
    return out


def test_plan_writes_every_picture_by_its_fixed_name(planned: Path) -> None:
    names = {p.name for p in planned.iterdir()}
    assert {
        "plan.json",
        "untangle.json",
        "layout.svg",
        "view3d.png",
        "report.html",
        "pinboard.pdf",
        "steps",
    } <= names
    steps = sorted(p.name for p in (planned / "steps").iterdir())
    stems = sorted({s.rsplit(".", 1)[0] for s in steps})
    assert all(re.fullmatch(r"\d\d-[a-z0-9-]+", s) for s in stems)
    assert all(f"{s}.svg" in steps and f"{s}.png" in steps for s in stems)
    assert any("weft" in s for s in stems) and any("untangle" in s for s in stems)
    assert (planned / "view3d.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(planned.rglob("*.tmp"))


def test_report_is_self_contained(planned: Path) -> None:
    html = (planned / "report.html").read_text()
    assert "plotly" in html.lower()
    assert not re.search(r"<script[^>]+src=", html), "no script is fetched from elsewhere"
    assert not re.search(r"<link[^>]+href=\"https?:", html), "no style sheet either"


def test_pinboard_is_a4_at_full_scale(planned: Path) -> None:
    pdf = (planned / "pinboard.pdf").read_bytes()
    boxes = re.findall(rb"/MediaBox \[ ?0 0 ([\d.]+) ([\d.]+) ?\]", pdf)
    assert boxes, "no pages"
    for w, h in boxes:  # A4 in points: 595 x 842
        assert abs(float(w) - 595.3) < 1 and abs(float(h) - 841.9) < 1


def test_report_loads_in_a_real_browser(planned: Path) -> None:
    chromium = shutil.which("chromium")
    if chromium is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is not installed: the test set-up installs it")
        pytest.skip("chromium is not installed here")
    from playwright.sync_api import sync_playwright

    errors: list[str] = []
    with sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=chromium,
            args=[
                "--no-sandbox",
                "--use-angle=swiftshader",
                "--enable-unsafe-swiftshader",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--no-first-run",
            ],
        )
        fits = []
        for name, width, height in (("report", 1100, 900), ("report-phone", 390, 844)):
            page = browser.new_page(viewport={"width": width, "height": height})
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto((planned / "report.html").as_uri())
            page.wait_for_selector("#view3d .gl-container canvas", timeout=30000)
            page.wait_for_timeout(1000)
            ARTIFACTS.mkdir(exist_ok=True)
            page.screenshot(path=str(ARTIFACTS / f"{name}.png"), full_page=True)
            assert page.locator("#view3d canvas").count() >= 1
            view = page.locator("#view3d").bounding_box()
            plot = page.locator("#view3d .main-svg").first.bounding_box()
            assert view is not None and plot is not None
            # the 3D view fits the page's width and its plot is not cut off below
            fits.append(
                view["width"] <= width
                and plot["y"] + plot["height"] <= view["y"] + view["height"] + 1
            )
            steps = page.locator("ol li").all_inner_texts()
            assert steps and all("_" not in s for s in steps), steps
            assert "True" not in page.locator("table").inner_text()
        browser.close()
    assert fits == [True, True]
    assert errors == []


def test_the_readmes_pictures_are_what_the_plans_draw_now() -> None:
    import subprocess
    import sys

    script = Path(__file__).resolve().parents[2] / "docs" / "make_figures.py"
    done = subprocess.run([sys.executable, str(script), "--check"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


HOSTILE = '3_1</title><script>alert("x")</script><h1>$\\frac{$ & <!--'


def test_a_hostile_knot_name_is_text_in_the_report_and_the_figures(tmp_path: Path) -> None:
    import html

    import matplotlib.pyplot as plt

    from knotloom import plan, read_knot
    from knotloom.pictures import report_html, view3d, write_pinboard

    p = plan(read_knot("3_1"))
    page = report_html(p.fixtures, p.motion, HOSTILE, {HOSTILE: HOSTILE})
    plain = report_html(p.fixtures, p.motion, "3_1", {"k": "v"})
    assert HOSTILE not in page and html.escape(HOSTILE, quote=False) in page  # as text
    assert page.count("<script") == plain.count("<script")  # none of the title's
    # matplotlib reads $...$ as mathtext, and a bad one raised: the name is text
    fig = view3d(p.fixtures, HOSTILE)
    fig.savefig(tmp_path / "view.png")
    plt.close(fig)
    assert write_pinboard(tmp_path / "pinboard.pdf", p.fixtures, p.motion, HOSTILE) > 0
