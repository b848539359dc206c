"""`pgswarm arena print-tags`: tags at real size (pixels per mm from the DPI), a 100 mm ruler,
the right codes (the project's AprilTag detector reads them back), PDF pages and errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from pgswarm.cli import main
from pgswarm.commands.arena import tag_pages
from pgswarm.errors import ConfigError
from pgswarm.perception.apriltag import TagDetector

HARDWARE = Path(__file__).resolve().parents[2] / "hardware"


def _split(page: np.ndarray) -> int:
    """The first all-white row below the tag's quiet border: tag above, caption and ruler below."""
    dark = (page < 200).any(axis=1)
    first = int(np.argmax(dark))
    return first + int(np.argmax(~dark[first:]))


def _black_square_px(page: np.ndarray) -> tuple[int, int]:
    """Width and height [px] of the black code square: the outermost black pixels above the
    caption."""
    top = page[: _split(page)]
    rows = np.nonzero((top < 64).any(axis=1))[0]
    cols = np.nonzero((top < 64).any(axis=0))[0]
    return int(cols[-1] - cols[0] + 1), int(rows[-1] - rows[0] + 1)


def test_png_tags_are_real_size_and_decode(tmp_path: Path):
    out = tmp_path / "tags"
    assert (
        main(
            ["arena", "print-tags", "--format", "png", "--dpi", "200", "--out", str(out), "--quiet"]
        )
        == 0
    )
    files = sorted(out.glob("*.png"))
    assert [f.name for f in files] == [f"tag36h11_{i:03d}.png" for i in range(4)]
    detector = TagDetector()
    for i, f in enumerate(files):
        img = Image.open(f)
        assert img.info["dpi"] == pytest.approx((200, 200), abs=0.01)
        page = np.asarray(img.convert("L"))
        assert page.shape == (round(297 / 25.4 * 200), round(210 / 25.4 * 200))  # A4
        w, h = _black_square_px(page)
        expected = 120.0 / 25.4 * 200  # the layout's 0.12 m tags
        assert abs(w - expected) <= 1.5 and abs(h - expected) <= 1.5
        found = detector.detect(page[: _split(page)])
        assert [d.tag_id for d in found] == [i]
        ruler = page[_split(page) :]
        rows = np.nonzero((ruler < 64).sum(axis=1) > 0.9 * 100 / 25.4 * 200)[0]
        assert rows.size  # a solid bar of ~100 mm
        bar = np.nonzero(ruler[rows[0]] < 64)[0]
        assert abs((bar[-1] - bar[0] + 1) - 100 / 25.4 * 200) <= 2


def test_pdf_has_a_page_per_tag_and_the_tag_map_source(tmp_path: Path):
    out = tmp_path / "pdf"
    args = [
        "arena",
        "print-tags",
        "--tag-map",
        str(HARDWARE / "arena_tags.yaml"),
        "--out",
        str(out),
    ]
    assert main([*args, "--quiet"]) == 0
    pdf = out / "tags.pdf"
    text = pdf.read_bytes()
    assert (
        text.startswith(b"%PDF") and text.count(b"/Type /Page\n") + text.count(b"/Type /Page ") >= 4
    )
    assert main([*args, "--quiet"]) == 1  # exists: needs --force
    assert main([*args, "--quiet", "--force"]) == 0


def test_a_tag_too_large_for_the_paper_is_refused():
    with pytest.raises(ConfigError, match="does not fit a4 paper"):
        tag_pages([(0, 0.3)], dpi=100, paper="a4")
    pages = tag_pages([(5, 0.05)], dpi=100, paper="letter")
    assert pages[0][0] == 5 and pages[0][2] == pytest.approx(50.0, abs=0.3)


def test_out_is_a_folder_checked_before_any_page_is_drawn(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import pgswarm.commands.arena as arena

    def no_pages(*args: object, **kwargs: object) -> None:
        raise AssertionError("pages drawn before --out was checked")

    monkeypatch.setattr(arena, "tag_pages", no_pages)
    assert main(["arena", "print-tags", "--out", str(tmp_path / "tags.pdf")]) == 1
    assert "--out: expected a folder, not a file name" in capsys.readouterr().err
    assert not (tmp_path / "tags.pdf").exists()
    (tmp_path / "tag36h11_002.png").write_bytes(b"earlier")
    assert main(["arena", "print-tags", "--format", "png", "--out", str(tmp_path)]) == 1
    assert "file exists; pass --force" in capsys.readouterr().err
    assert (tmp_path / "tag36h11_002.png").read_bytes() == b"earlier"
    assert not (tmp_path / "tag36h11_000.png").exists()
