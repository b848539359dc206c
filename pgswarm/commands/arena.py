"""``pgswarm arena print-tags``: the arena's tag36h11 markers as printable pages at real size.

Each tag of the layout (or of a measured tag map, ``--tag-map hardware/arena_tags.yaml``) gets
one page: the code with its white quiet border (one cell, as the AprilTag reference images),
sized so that the black square's edge is the tag's ``size``; a caption with the tag id, the
family, the black square's printed edge in mm and the scale (``1:1 at DPI dpi``), and a 100 mm
ruler to check the printer did not scale the page. ``--format pdf`` (default) writes one PDF
with a page per tag (A4 or US letter at ``--dpi``); ``--format png`` writes one PNG per tag with
its DPI in the file. Print at 100 % ("actual size", never "fit to page") and measure the ruler.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from pgswarm.commands._common import (
    HelpFormatter,
    add_force,
    add_quiet,
    add_scenario,
    check_out_dir,
    exit_epilog,
    scenario_of,
)

__all__ = ["PAPERS", "register", "tag_pages"]

PAPERS = {"a4": (210.0, 297.0), "letter": (215.9, 279.4)}
"""Paper sizes (width, height) [mm]."""
RULER_MM = 100.0
MM_PER_INCH = 25.4


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``arena`` subcommand (``arena print-tags``)."""
    p = subparsers.add_parser(
        "arena",
        help="arena tools: print the AprilTags at real size (arena print-tags)",
        epilog=exit_epilog(),
        formatter_class=HelpFormatter,
    )
    sub = p.add_subparsers(dest="arena_command", metavar="ACTION", required=True)
    s = sub.add_parser(
        "print-tags",
        help="write the arena's tag36h11 images at real size as PDF or PNG",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
        epilog=exit_epilog(),
        formatter_class=HelpFormatter,
    )
    add_scenario(s, optional="brick_layering", alias=True)
    s.add_argument(
        "--layout", default=None, metavar="NAME", help="scenario layout (default: the scenario's)"
    )
    s.add_argument(
        "--tag-map",
        default=None,
        metavar="PATH",
        help="a tag map YAML (hardware/arena_tags.yaml) instead of the scenario's tags",
    )
    s.add_argument(
        "--format",
        default="pdf",
        choices=("pdf", "png"),
        help="pdf: DIR/tags.pdf, a page per tag; png: DIR/tag36h11_NNN.png per tag",
    )
    s.add_argument("--dpi", type=int, default=300, help="print resolution [dots per inch]")
    s.add_argument("--paper", default="a4", choices=sorted(PAPERS), help="paper size")
    s.add_argument(
        "--out", default="out/tags", metavar="DIR", help="output folder (made if missing)"
    )
    add_force(s)
    add_quiet(s)
    s.set_defaults(func=_cmd_print_tags)


def _tags(args: argparse.Namespace) -> tuple[list[tuple[int, float]], str]:
    """(id, black square edge [m]) of every tag, sorted by id, and where they came from."""
    if args.tag_map:
        from pgswarm.perception.tag_map import TagMap

        tm = TagMap.load(args.tag_map)
        return sorted((int(i), float(s)) for i, s in tm.sizes.items()), str(args.tag_map)
    from pgswarm.scenario import load_scenario

    scenario = load_scenario(scenario_of(args, "brick_layering") or "brick_layering")
    name = args.layout or scenario.default_layout
    layout = scenario.layout(name)
    return sorted((t.id, float(t.size)) for t in layout.tags), f"{scenario.name} layout {name}"


def tag_pages(
    tags: list[tuple[int, float]], dpi: int = 300, paper: str = "a4", source: str = ""
) -> list[tuple[int, Any, float]]:
    """One page image per tag: (id, PIL image (paper size at ``dpi``, mode L), the printed
    black-square edge [mm] after rounding to whole pixels).

    Raises:
        ConfigError: a tag (with its quiet border and caption) does not fit the paper, or a bad
            dpi.
    """
    from PIL import Image, ImageDraw, ImageFont

    from pgswarm.errors import ConfigError
    from pgswarm.sim.tags import TAG_CELLS, TAG_FAMILY, tag_image

    if not 72 <= dpi <= 2400:
        raise ConfigError(f"must be 72..2400, got {dpi}", key="--dpi")
    width_mm, height_mm = PAPERS[paper]
    px_per_mm = dpi / MM_PER_INCH
    page_w, page_h = round(width_mm * px_per_mm), round(height_mm * px_per_mm)
    font = ImageFont.load_default(size=max(10, round(4.0 * px_per_mm)))
    pages = []
    for tag_id, size in tags:
        edge_px = round(size * 1000.0 * px_per_mm)  # the black square [px]
        cell_px = edge_px / TAG_CELLS
        total_px = round(cell_px * (TAG_CELLS + 2))  # with the one-cell quiet border
        margin = round(15 * px_per_mm)
        if total_px > page_w - 2 * margin or total_px + round(60 * px_per_mm) > page_h:
            raise ConfigError(
                f"tag {tag_id} of {size * 1000:.0f} mm does not fit {paper} paper with its quiet "
                "border, caption and ruler; use --paper or print it in parts",
                key="--paper",
            )
        code = Image.fromarray(tag_image(tag_id, cell_px=1, quiet_cells=1))
        code = code.resize((total_px, total_px), Image.Resampling.NEAREST)
        page = Image.new("L", (page_w, page_h), 255)
        x0 = (page_w - total_px) // 2
        y0 = margin
        page.paste(code, (x0, y0))
        draw = ImageDraw.Draw(page)
        # A thin grey outline of the quiet border (a cutting guide).
        draw.rectangle([x0 - 1, y0 - 1, x0 + total_px, y0 + total_px], outline=160, width=1)
        printed_mm = total_px * TAG_CELLS / (TAG_CELLS + 2) / px_per_mm  # as resized
        text_y = y0 + total_px + round(8 * px_per_mm)
        lines = [
            f"{TAG_FAMILY}  id {tag_id}",
            f"black square {printed_mm:.1f} mm (tag size {size * 1000:.1f} mm); with white "
            f"border {total_px / px_per_mm:.1f} mm",
            f"scale 1:1 at {dpi} dpi on {paper.upper()}: print at 100 % (actual size), never "
            "fit to page",
            f"the bar below must measure {RULER_MM:.0f} mm" + (f"   [{source}]" if source else ""),
        ]
        for k, line in enumerate(lines):
            draw.text((margin, text_y + k * round(6 * px_per_mm)), line, fill=0, font=font)
        ruler_y = text_y + len(lines) * round(6 * px_per_mm) + round(4 * px_per_mm)
        ruler_px = round(RULER_MM * px_per_mm)
        draw.rectangle([margin, ruler_y, margin + ruler_px, ruler_y + round(2 * px_per_mm)], fill=0)
        for mm in range(0, int(RULER_MM) + 1, 10):
            x = margin + round(mm * px_per_mm)
            draw.line([x, ruler_y - round(2 * px_per_mm), x, ruler_y], fill=0, width=2)
        pages.append((tag_id, page, printed_mm))
    return pages


def _cmd_print_tags(args: argparse.Namespace) -> int:
    from pgswarm.errors import ConfigError

    tags, source = _tags(args)
    if not tags:
        raise ConfigError(f"no tags in {source}", key="--layout")
    if args.format == "pdf":
        names = ["tags.pdf"]
    else:
        names = [f"tag36h11_{tag_id:03d}.png" for tag_id, _ in tags]
    targets = list(check_out_dir(args.out, names, bool(args.force)).values())
    pages = tag_pages(tags, args.dpi, args.paper, source)
    Path(args.out).mkdir(parents=True, exist_ok=True)
    if args.format == "pdf":
        first, *rest = [page for _, page, _ in pages]
        first.save(targets[0], "PDF", resolution=float(args.dpi), save_all=True, append_images=rest)
    else:
        for target, (_, page, _) in zip(targets, pages, strict=True):
            page.save(target, "PNG", dpi=(args.dpi, args.dpi))
    if not args.quiet:
        for tag_id, _, mm in pages:
            print(f"tag {tag_id}: black square {mm:.1f} mm at {args.dpi} dpi")
        print(
            f"wrote {', '.join(str(t) for t in targets)} (print at 100 %, measure the 100 mm bar)"
        )
    return 0
