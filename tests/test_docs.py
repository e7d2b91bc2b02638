"""The Sphinx documentation builds without a warning, and its pages work offline.

One build (``sphinx -W``, the example gallery included) is shared by the tests
of this module; they read the HTML it wrote, with no browser:

* no page loads a script, style sheet, font or image from the network;
* the pages with equations load MathJax from ``_static`` and its files are there;
* every script of ``examples/`` is in the gallery, with a thumbnail, its code and
  its downloads as ``.py`` and ``.ipynb``;
* every module of railss has its page in the API reference.
"""

import json
import pkgutil
import re
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

ROOT = Path(__file__).parent.parent
DOCS = ROOT / "docs"
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))
REMOTE = re.compile(r"^\s*(https?:)?//", re.IGNORECASE)

# (tag, attribute) pairs that make a browser fetch the URL when the page loads
LOADED = {
    ("script", "src"),
    ("link", "href"),
    ("img", "src"),
    ("img", "srcset"),
    ("source", "src"),
    ("source", "srcset"),
    ("iframe", "src"),
    ("embed", "src"),
    ("object", "data"),
    ("video", "src"),
    ("audio", "src"),
}


class Page(HTMLParser):
    """The tags of one HTML page, as (tag, {attribute: value}) in document order."""

    def __init__(self, path: Path):
        super().__init__()
        self.path = path
        self.tags: list[tuple[str, dict[str, str]]] = []
        self.styles: list[str] = []
        self._in_style = False
        self.feed(path.read_text(encoding="utf-8"))

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, {k: v or "" for k, v in attrs}))
        self._in_style = tag == "style"

    def handle_endtag(self, tag):
        self._in_style = False

    def handle_data(self, data):
        if self._in_style:
            self.styles.append(data)

    def find(self, tag: str, **attrs: str) -> list[dict[str, str]]:
        """Attributes of the ``tag`` elements whose attributes contain the given values."""
        return [
            a for t, a in self.tags if t == tag and all(v in a.get(k, "") for k, v in attrs.items())
        ]

    def local(self, url: str) -> Path:
        """The file a relative URL of this page points to."""
        return (self.path.parent / unquote(urlsplit(url).path)).resolve()


def remote_urls_in_css(text: str) -> list[str]:
    """``url(...)`` and ``@import`` targets of a style sheet that are on the network."""
    urls = re.findall(r"url\(\s*['\"]?([^'\")]+)", text)
    urls += re.findall(r"@import\s+['\"]([^'\"]+)", text)
    return [u for u in urls if REMOTE.match(u)]


@pytest.fixture(scope="module")
def html(tmp_path_factory) -> Path:
    """Build the documentation once: the HTML directory."""
    pytest.importorskip("sphinx")
    out = tmp_path_factory.mktemp("html")
    proc = subprocess.run(
        [sys.executable, "-m", "sphinx", "-E", "-W", "-b", "html", "-q", str(DOCS), str(out)],
        capture_output=True,
        text=True,
        check=False,
        timeout=600,
        cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return out


@pytest.fixture(scope="module")
def pages(html) -> dict[str, Page]:
    return {p.relative_to(html).as_posix(): Page(p) for p in sorted(html.rglob("*.html"))}


@pytest.mark.slow
def test_docs_build_cleanly(html):
    assert (html / "index.html").exists()
    # every figure the pages reference is there
    for page in DOCS.glob("*.rst"):
        for line in page.read_text().splitlines():
            if ".. image::" in line or ".. figure::" in line:
                assert (DOCS / line.split("::", 1)[1].strip()).exists(), line


@pytest.mark.slow
def test_no_page_loads_anything_from_the_network(html, pages):
    assert len(pages) > 50  # the guide, the gallery and the API pages
    loaded = []
    for name, page in pages.items():
        for tag, attrs in page.tags:
            for attr, value in attrs.items():
                urls = [u.split()[0] for u in value.split(",") if u.strip()]
                if attr == "srcset" and (tag, attr) in LOADED:
                    loaded += [(name, tag, u) for u in urls if REMOTE.match(u)]
                elif (tag, attr) in LOADED and REMOTE.match(value):
                    loaded.append((name, tag, value))
            if "style" in attrs and remote_urls_in_css(attrs["style"]):
                loaded.append((name, tag, attrs["style"]))
        for css in page.styles:
            loaded += [(name, "style", u) for u in remote_urls_in_css(css)]
    for css in html.rglob("*.css"):
        name = css.relative_to(html).as_posix()
        loaded += [(name, "css", u) for u in remote_urls_in_css(css.read_text())]
    assert not loaded, loaded[:10]


def test_the_network_check_sees_a_remote_font():
    # the check above on a page written here: it must flag every kind of remote load
    assert remote_urls_in_css("@font-face { src: url('https://example.org/f.woff2') }")
    assert remote_urls_in_css('@import "//example.org/x.css";')
    assert not remote_urls_in_css("@import '../basic.css'; a { background: url(x.png) }")


@pytest.mark.slow
def test_math_is_rendered_by_the_bundled_mathjax(html, pages):
    with_math = [p for p in pages.values() if p.find("span", **{"class": "math"})]
    with_math += [p for p in pages.values() if p.find("div", **{"class": "math"})]
    assert {"indices.html", "tracks.html", "active.html"} <= {
        p.path.relative_to(html).as_posix() for p in with_math
    }
    for page in with_math:
        scripts = [a["src"] for a in page.find("script") if "mathjax" in a.get("src", "").lower()]
        assert scripts, f"{page.path.name}: no MathJax script"
        for src in scripts:
            assert not REMOTE.match(src), src
            path = page.local(src)
            assert path.is_file(), src
            assert path.is_relative_to(html / "_static"), src
    # the CHTML output's fonts, which MathJax loads next to its script
    fonts = html / "_static" / "mathjax" / "output" / "chtml" / "fonts" / "woff-v2"
    assert len(list(fonts.glob("*.woff"))) > 10


@pytest.mark.slow
def test_every_example_is_in_the_gallery(html, pages):
    index = pages["auto_examples/index.html"]
    thumbs = index.find("div", **{"class": "sphx-glr-thumbcontainer"})
    assert len(thumbs) == len(EXAMPLES)
    images = {Path(a["src"]).name for a in index.find("img") if "_thumb." in a.get("src", "")}
    for script in EXAMPLES:
        stem = script.stem
        assert f"sphx_glr_{stem}_thumb.png" in images, stem
        assert (html / "_images" / f"sphx_glr_{stem}_thumb.png").is_file(), stem
        page = pages[f"auto_examples/{stem}.html"]
        downloads = [a["href"] for a in page.find("a", **{"class": "download"})]
        files = {}
        for suffix in (".py", ".ipynb"):
            (href,) = [h for h in downloads if h.endswith(stem + suffix)]
            files[suffix] = page.local(href)
            assert files[suffix].is_file(), href
        assert files[".py"].read_text() == script.read_text(), stem  # the script as it is
        notebook = json.loads(files[".ipynb"].read_text())
        code = ["".join(c["source"]) for c in notebook["cells"] if c["cell_type"] == "code"]
        assert 'sys.argv[1:] = ["railss-output"]' in code[0], stem  # not the kernel's argv
        assert len(code) > 1, stem
        # its code is shown, and it ran: its printed output is on the page
        assert page.find("div", **{"class": "highlight-Python"}), stem
        assert page.find("div", **{"class": "sphx-glr-script-out"}), stem


@pytest.mark.slow
def test_the_gallery_shows_the_figures_the_examples_save(pages):
    # each of these scripts saves figures into its output directory (see their text)
    for stem in ("active_skyhook", "bode_and_modes", "measured_track", "paper_figures"):
        page = pages[f"auto_examples/{stem}.html"]
        shown = [a for a in page.find("img") if f"sphx_glr_{stem}_0" in a.get("src", "")]
        assert shown, stem
        assert all(page.local(a["src"]).is_file() for a in shown), stem
    # the tutorial leaves its four figures open (profile, sweep, Bode, active): all are shown
    page = pages["auto_examples/plot_0_getting_started.html"]
    assert len([a for a in page.find("img") if "sphx_glr_plot_0_getting" in a["src"]]) == 4


@pytest.mark.slow
def test_every_module_has_an_api_page(html):
    import railss

    names = ["railss"] + [
        m.name for m in pkgutil.walk_packages(railss.__path__, "railss.") if "._" not in m.name
    ]
    missing = [n for n in names[1:] if not (html / "generated" / f"{n}.html").is_file()]
    assert not missing
    # the table of the top-level names links each to the page that documents it
    api = Page(html / "api.html")
    linked = {a.get("title") for a in api.find("a", **{"class": "reference internal"})}
    for name in railss.__all__:
        assert f"{getattr(railss, name).__module__}.{name}" in linked, name
    page = Page(html / "generated" / "railss.ride.comfort_index.html")
    assert page.find("table", **{"class": "autosummary"})  # the summary table
    assert page.find("dt", id="railss.ride.comfort_index.comfort")  # and the function itself
