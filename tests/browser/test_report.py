#!/usr/bin/env python3
"""The HTML report of `sandref diff` in a real browser (docs/compare.md, "Reports and heat maps").

Renders two small frames (dunes, and dunes with a different rim exponent), writes their report
with `sandref diff --html`, opens it from file:// in headless Chromium driven by Selenium and
checks that the page loads without a console error, that every image decodes, that it loads
nothing but data: URIs, and that the swipe and the toggle show the reference's and the test's
pixel colours exactly; and that the JUnit XML of the same run parses. One line per check;
exit 0 when all pass, 1 when one fails, 77 (skipped) when Selenium, Chromium or its driver is
not installed.

Usage: test_report.py SANDREF SOURCE_DIR
"""
import base64
import os
import re
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree
import zlib

SKIP = 77
LIMIT_S = 30.0


def decode_png(data):
    """(width, height, rows of (r, g, b) tuples) of an 8-bit RGB or RGBA, non-interlaced PNG."""
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    pos, idat, width = 8, b"", None
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            width, height, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or ctype not in (2, 6) or interlace != 0:
                raise ValueError("unsupported PNG: depth %d, colour type %d" % (depth, ctype))
            bpp = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
        elif kind == b"IEND":
            break
    raw = zlib.decompress(idat)
    stride = width * bpp
    rows, prev = [], bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pred) & 255
            elif f != 0:
                raise ValueError("bad PNG filter %d" % f)
        rows.append([tuple(line[x * bpp:x * bpp + 3]) for x in range(width)])
        prev = line
    return width, height, rows


class Checks:
    def __init__(self):
        self.failed = 0

    def check(self, ok, what, detail=""):
        print(("ok - " if ok else "FAIL - ") + what + ("" if ok or not detail else ": " + detail))
        if not ok:
            self.failed += 1
        return ok


def free_loopback_port():
    """A TCP port free on 127.0.0.1 at the time of asking."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def wait_for_port(port, process, timeout_s):
    """Waits until `process` accepts connections on 127.0.0.1:port (bounded in time)."""
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if process.poll() is not None:
            raise RuntimeError("chromedriver exited with status %d" % process.returncode)
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
            sock.settimeout(0.2)
            if sock.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.05)
    raise RuntimeError("chromedriver did not listen on 127.0.0.1:%d within %.0f s" %
                       (port, timeout_s))


def main():
    if len(sys.argv) != 3:
        print(__doc__.strip().splitlines()[-1])
        return 2
    sandref, source = sys.argv[1], sys.argv[2]
    try:
        from selenium import webdriver
    except ImportError:
        print("SKIP - python3-selenium is not installed")
        return SKIP
    chromium = shutil.which("chromium")
    driver_bin = shutil.which("chromedriver")
    if not chromium or not driver_bin:
        print("SKIP - chromium or chromium-driver is not installed")
        return SKIP

    start = time.monotonic()
    checks = Checks()
    work = tempfile.mkdtemp(prefix="sandref-browser-")
    driver = chromedriver = None
    try:
        scene = os.path.join(source, "scenes", "dunes.json")
        size = ["--width", "160", "--height", "90", "--threads", "2", "-q"]
        ref, test = os.path.join(work, "ref.exr"), os.path.join(work, "rim.exr")
        subprocess.run([sandref, "render", scene, "-o", ref] + size, check=True)
        subprocess.run([sandref, "render", scene, "-o", test, "--set",
                        "materials.sand.rim.power=5.5"] + size, check=True)
        page = os.path.join(work, "report.html")
        junit = os.path.join(work, "junit.xml")
        diff = subprocess.run([sandref, "diff", ref, test, "--html", page, "--junit", junit,
                               "--quiet", "--threads", "2"])
        checks.check(diff.returncode == 1, "diff of the rim change fails (status 1)",
                     "status %d" % diff.returncode)
        # The JUnit XML parses, with one suite, a testcase per layer and the 3 failing layers.
        root = xml.etree.ElementTree.parse(junit).getroot()
        suites = root.findall("testsuite")
        cases = [c for s in suites for c in s.findall("testcase")]
        failing = sorted(c.get("name") for c in cases if c.find("failure") is not None)
        checks.check(len(suites) == 1 and suites[0].get("name") == "sandref diff" and
                     len(cases) == int(suites[0].get("tests")) > 0 and
                     failing == ["beauty", "compose", "rim"],
                     "the JUnit XML parses: one suite, the failing layers beauty, compose, rim",
                     "%d suites, %d cases, failing %s" % (len(suites), len(cases), failing))
        if not checks.check(os.path.isfile(page), "diff wrote the report"):
            return 1
        html = open(page, encoding="utf-8").read()
        urls = re.findall(r"https?://[^\s\"'<>]*", html)
        checks.check(not urls, "the page names no http(s) URL", ", ".join(urls[:3]))

        opts = webdriver.ChromeOptions()
        opts.binary_location = chromium
        for a in ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-extensions",
                  "--no-first-run", "--disable-background-networking", "--disable-sync",
                  "--force-device-scale-factor=1", "--force-color-profile=srgb",
                  "--window-size=1400,1200", "--user-data-dir=" + os.path.join(work, "profile"),
                  # nothing may leave the machine: every host name fails, every proxy is dead
                  "--host-resolver-rules=MAP * ~NOTFOUND", "--proxy-server=127.0.0.1:9"]:
            opts.add_argument(a)
        opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
        # The driver is started here, listening on 127.0.0.1 only, and reached by address: nothing
        # depends on the name "localhost" resolving (a minimal system may have no /etc/hosts).
        # Chromium's driver reaches the browser's DevTools as "localhost": say so plainly when the
        # name does not resolve, rather than with the driver's "unable to connect to renderer".
        try:
            socket.gethostbyname("localhost")
        except OSError as e:
            raise RuntimeError("the name localhost does not resolve (%s); Chromium's driver needs "
                               "it (an /etc/hosts line '127.0.0.1 localhost')" % e)
        port = free_loopback_port()
        chromedriver = subprocess.Popen(
            [driver_bin, "--port=%d" % port, "--allowed-ips=127.0.0.1"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        url = "http://127.0.0.1:%d" % port
        wait_for_port(port, chromedriver, 10.0)
        driver = webdriver.Remote(command_executor=url, options=opts)
        driver.set_page_load_timeout(20)
        driver.get("file://" + page)
        checks.check(driver.title.startswith("sandref diff: FAIL"), "the page loads",
                     "title %r" % driver.title)
        driver.execute_script("return document.fonts ? document.fonts.ready : null")
        bad = driver.execute_script(
            "return Array.from(document.images).filter(function (i) {"
            "  return !(i.complete && i.naturalWidth > 0); })"
            ".map(function (i) { return i.id || i.getAttribute('data-role') || '?'; });")
        count = driver.execute_script("return document.images.length;")
        checks.check(count > 0 and not bad, "every <img> is decoded (%d)" % count, repr(bad))
        loaded = driver.execute_script(
            "return performance.getEntriesByType('resource').map(function (e) { return e.name; })"
            ".filter(function (n) { return n.indexOf('data:') !== 0; });")
        checks.check(not loaded, "the page loads nothing but data: URIs", repr(loaded[:3]))

        # The beauty layer's reference and test as the page holds them, decoded here.
        layer = driver.execute_script(
            "var l = JSON.parse(document.getElementById('sandref-data').textContent).layers;"
            "return l.findIndex(function (x) { return x.name === 'beauty'; });")
        images = {}
        for role in ("ref", "test"):
            src = driver.execute_script(
                "return document.getElementById('img-%d-%s').src;" % (layer, role))
            images[role] = decode_png(base64.b64decode(src.split(",", 1)[1]))[2]
        best, px, py = -1, 0, 0
        for y in range(90):
            for x in range(160):
                a, b = images["ref"][y][x], images["test"][y][x]
                d = sum(abs(a[k] - b[k]) for k in range(3))
                if d > best:
                    best, px, py = d, x, y
        checks.check(best > 0, "the rim change shows in the beauty layer's display values",
                     "identical")

        def pixel_on_screen(stage_id):
            vp = driver.execute_script("return sandrefReport.viewport();")
            z = vp["zoom"]
            sx = int(px * z - round(vp["x0"] * z) + z // 2)
            sy = int(py * z - round(vp["y0"] * z) + z // 2)
            el = driver.find_element("id", stage_id)
            driver.execute_script("arguments[0].scrollIntoView({block: 'center'});", el)
            w, h, rows = decode_png(el.screenshot_as_png)
            if not (0 <= sx < w and 0 <= sy < h):
                raise AssertionError("pixel (%d, %d) is off the %dx%d stage" % (sx, sy, w, h))
            return rows[sy][sx]

        driver.execute_script(
            "sandrefReport.setLayer('beauty'); sandrefReport.setMode('swipe');"
            "var v = sandrefReport.viewport();"
            "sandrefReport.setView(8, %d - v.width / 16, %d - v.height / 16);" % (px, py))
        driver.execute_script("sandrefReport.setSwipe(0);")
        at0 = pixel_on_screen("st-swipe")
        driver.execute_script("sandrefReport.setSwipe(100);")
        at100 = pixel_on_screen("st-swipe")
        want = "ref %s, test %s" % (images["ref"][py][px], images["test"][py][px])
        checks.check(at0 != at100, "the swipe changes pixel (%d, %d)" % (px, py),
                     "%s both; %s" % (at0, want))
        checks.check(at0 == images["ref"][py][px], "swipe at 0 shows the reference's colour",
                     "%s; %s" % (at0, want))
        checks.check(at100 == images["test"][py][px], "swipe at 100 shows the test's colour",
                     "%s; %s" % (at100, want))
        # The slider itself drives the same view.
        driver.execute_script(
            "var s = document.getElementById('swipe'); s.value = '0';"
            "s.dispatchEvent(new Event('input'));")
        checks.check(pixel_on_screen("st-swipe") == at0, "the slider at 0 shows the reference")

        driver.execute_script("sandrefReport.setMode('toggle');")
        before = pixel_on_screen("st-toggle")
        driver.find_element("tag name", "body").send_keys("t")
        after = pixel_on_screen("st-toggle")
        checks.check(before == at0 and after == at100, "the T key toggles reference and test",
                     "%s then %s; %s" % (before, after, want))

        severe = [e for e in driver.get_log("browser") if e.get("level") == "SEVERE"]
        checks.check(not severe, "no console error", repr(severe[:3]))
    except Exception as e:  # a failed step is a failed check, with its reason
        checks.check(False, "the test ran to its end", "%s: %s" % (type(e).__name__, e))
    finally:
        if driver is not None:
            try:
                driver.quit()
            except Exception:
                pass
        if chromedriver is not None and chromedriver.poll() is None:
            os.kill(chromedriver.pid, signal.SIGKILL)
            chromedriver.wait()
        shutil.rmtree(work, ignore_errors=True)
    elapsed = time.monotonic() - start
    checks.check(elapsed < LIMIT_S, "finished in %.1f s (limit %.0f s)" % (elapsed, LIMIT_S))
    return 1 if checks.failed else 0


if __name__ == "__main__":
    sys.exit(main())
