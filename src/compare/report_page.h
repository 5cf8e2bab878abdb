// The fixed parts of the HTML report's page (report_html.cpp): its style sheet and its script.
#pragma once

namespace sandref::compare::detail {

// The style sheet, inlined in <style>.
extern const char* const kReportCss;

// The viewer, inlined in <script>: reads the page's data (a JSON <script id="sandref-data">) and
// the images stored once in <div id="sandref-store">, and shows the selected layer in linked
// panes (toggle, swipe, side by side; integer zoom with nearest upscaling, pan by dragging).
// It exposes window.sandrefReport = {setLayer(name), setMode(m), setView(zoom, x0, y0),
// setSwipe(percent), viewport()} for tests and for links in the page.
extern const char* const kReportJs;

} // namespace sandref::compare::detail
