"""The browser the page and notebook tests use: headless Chromium gives a WebGPU device here."""


def test_headless_chromium_has_webgpu(browser, serve, tmp_path):
    (tmp_path / "index.html").write_text("<!doctype html><title>probe</title>")
    page = browser.new_page()
    page.goto(serve(tmp_path) + "/index.html")
    got = page.evaluate(
        """async () => {
            if (!navigator.gpu) return "no navigator.gpu";
            const adapter = await navigator.gpu.requestAdapter();
            if (!adapter) return "no adapter";
            const device = await adapter.requestDevice();
            return device ? "device" : "no device";
        }"""
    )
    page.close()
    assert got == "device"
