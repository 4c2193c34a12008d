// Render the math that pymdownx.arithmatex (generic mode) leaves in <span|div class="arithmatex">,
// with the KaTeX copy shipped in docs/assets/katex (no CDN: the site works offline).
document.addEventListener("DOMContentLoaded", function () {
  document.querySelectorAll(".arithmatex").forEach(function (el) {
    var tex = el.textContent.trim();
    var display = el.tagName === "DIV";
    if (display && tex.startsWith("\\[")) { tex = tex.slice(2, -2); }
    else if (!display && tex.startsWith("\\(")) { tex = tex.slice(2, -2); }
    try { katex.render(tex, el, { displayMode: display, throwOnError: false }); }
    catch (e) { el.title = String(e); }
  });
});
