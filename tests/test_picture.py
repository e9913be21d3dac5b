"""Maps that say what they show: titled storey panels, legend, axes, scale bar, north arrow."""

import numpy as np
import pytest

import navcell
from navcell import picture
from navcell.picture import INK, PAPER, Panel, compose_map, render_storeys
from navcell.scenes import SceneBuilder, demo_building


def contains(image, part):
    """Where ``part`` sits, pixel for pixel, inside ``image`` (or None)."""
    h, w = part.shape[:2]
    for y, x in zip(*np.nonzero((image == part[0, 0]).all(axis=2))):
        if (image[y:y + h, x:x + w].shape == part.shape
                and (image[y:y + h, x:x + w] == part).all()):
            return int(y), int(x)
    return None


def raster(seed, h=40, w=60):
    return np.random.default_rng(seed).integers(0, 256, (h, w, 3), dtype=np.uint8)


def title_image(text):
    image = np.full((16, picture._text_width(text, 2), 3), PAPER, dtype=np.uint8)
    picture._text(image, 0, 0, text, INK, 2)
    return image


def test_each_storey_raster_is_kept_whole_with_the_legend_colours():
    panels = [Panel("Storey 1", 0.0, raster(1), (0.0, 0.0), 0.1),
              Panel("Storey 2", 3.2, raster(2), (0.0, 0.0), 0.1)]
    legend = [("reached", (120, 190, 120)), ("unreachable", (215, 60, 50))]
    image = compose_map(panels, legend)
    first, second = contains(image, panels[0].raster), contains(image, panels[1].raster)
    assert first is not None and second is not None
    assert first[0] == second[0] and first[1] < second[1]    # side by side, lowest first
    # a frame of ink round each raster
    y, x = first
    assert (image[y - 1, x - 1:x + 61] == INK).all() and (image[y + 40, x - 1:x + 61] == INK).all()
    for _, colour in legend:
        assert contains(image, np.full((9, 9, 3), colour, dtype=np.uint8)) is not None


def test_more_storeys_wrap_into_rows_of_at_most_three():
    panels = [Panel(f"Storey {k}", float(k), raster(k), (0.0, 0.0), 0.1) for k in range(4)]
    image = compose_map(panels, [])
    places = [contains(image, p.raster) for p in panels]
    assert len({y for y, _ in places}) == 2 and len({x for _, x in places}) == 2   # 2 x 2


def test_titles_name_the_storey_and_its_floor_height():
    image = compose_map([Panel("Storey 2", 3.2, raster(3), (0.0, 0.0), 0.1)], [])
    assert contains(image, title_image("Storey 2, floor at z = 3.20")) == \
        (picture.MARGIN, picture.MARGIN)


def test_scale_bar_is_a_round_length_in_scene_units():
    image = np.full((40, 300, 3), PAPER, dtype=np.uint8)
    picture._scale_bar(image, 10, 5, 2.0, 0.05)      # 2 units at 0.05 a pixel: 40 pixels
    top = np.flatnonzero((image[5] == INK).all(axis=1))
    assert top[0] == 10 and top[-1] == 50
    assert [picture._round_length(v) for v in (7.3, 0.23, 1.0, 1999.0)] == [5, 0.2, 1, 1000]
    assert picture._ticks(-2.1, 22.3, 5.0) == [0, 5, 10, 15, 20]
    assert [picture._number(v, s) for v, s in ((3.2, 0.01), (-0.001, 0.01), (10.0, 5.0),
                                                 (2.5, 0.5))] == ["3.20", "0.00", "10", "2.5"]


def test_text_comes_from_the_built_in_font():
    image = np.full((8, 40, 3), PAPER, dtype=np.uint8)
    picture._text(image, 0, 0, "N?", INK)
    drawn = (image == INK).all(axis=2)
    np.testing.assert_array_equal(drawn[:, :5], picture.GLYPHS["N"])
    unknown = np.full((8, 5, 3), PAPER, dtype=np.uint8)
    picture._text(unknown, 0, 0, "\u00b5", INK)        # a character the font lacks: "?"
    np.testing.assert_array_equal((unknown == INK).all(axis=2), picture.GLYPHS["?"])
    assert picture._text_width("N?") == 11


def test_no_panels_is_an_error():
    with pytest.raises(ValueError, match="no panels"):
        compose_map([], [("x", (0, 0, 0))])


def test_cell_map_has_a_titled_panel_per_storey():
    cells = navcell.build(demo_building(), navcell.Avatar())
    image, bands = render_storeys(cells, width=200)
    assert len(bands) == 2
    for title in ("Storey 1, floor at z = 0.00", "Storey 2, floor at z = 3.20"):
        assert contains(image, title_image(title)) is not None, title


def test_walls_and_small_floors_are_drawn_though_in_no_cell():
    # a wall standing on the ground, one hung above it, and a tread: only the standing
    # wall and the tread appear (the cells have neither)
    b = SceneBuilder().floor(0, 0, 10, 10).wall(2, 1, 2, 9, 0, 2.5).wall(8, 1, 8, 9, 2.2, 3)
    b.box(4, 4, 5, 4.3, 0, 0.17)
    cells = navcell.build(b.mesh(), navcell.Avatar())
    raster = picture.render_map(cells, width=300, storey=(-np.inf, np.inf, 0.0))
    pixel = 10.6 / 300                  # the region: the scene and 3% of it all round
    wall = np.all(raster == picture.WALL, axis=2)
    columns = np.flatnonzero(wall.any(axis=0)) * pixel - 0.3
    assert wall.any() and abs(columns.mean() - 2) < 0.1      # the standing wall only
    row, column = int((10.3 - 4.15) / pixel), int((4.5 + 0.3) / pixel)
    assert tuple(raster[row, column]) == picture.LOOSE


def test_shades_depend_on_the_count_and_the_scale_only():
    # a storey whose cells have at most 2 faces over them shades them as a storey with more
    # does when both are drawn on the same scale (render_storeys passes the largest count)
    np.testing.assert_array_equal(picture._shades([1, 2], top=4),
                                  picture._shades([1, 2, 4, 3], top=4)[:2])
    assert not (picture._shades([2], top=4) == picture._shades([2], top=2)).all()


def test_a_panel_without_pixels_is_an_error():
    for bad in (Panel("empty", 0.0, np.zeros((0, 5, 3), np.uint8), (0, 0), 0.1),
                Panel("flat", 0.0, raster(4), (0, 0), 0.0)):
        with pytest.raises(ValueError, match=repr(bad.title)):
            compose_map([bad], [])
