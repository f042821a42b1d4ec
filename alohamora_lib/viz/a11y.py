"""What the explorer adds for keyboards and screen readers that ipywidgets 8 does not give.

ipywidgets' sliders are noUiSlider handles (``role="slider"``, reachable with Tab, moved
with the arrow keys) with no accessible name, and a selection slider's handle announces
its index ("8"), not its value ("0.960"). :data:`SCRIPT`, run by the front end beside the
explorer, names every handle after its slider's description and gives it the value its
readout shows; :data:`STYLE` draws a visible focus ring on every control and underlines
the page's links (so that they do not stand out by colour alone).
"""
from __future__ import annotations

#: CSS for the explorer's page: a focus ring on every control, links underlined.
STYLE = """<style>
.alohamora-explorer :focus-visible, .alohamora-explorer .noUi-handle:focus {
  outline: 3px solid #1a4fa0 !important; outline-offset: 2px; }
.jp-RenderedHTMLCommon a[href], .jp-RenderedMarkdown a[href] { text-decoration: underline !important; }
</style>"""

#: JavaScript: name each slider handle of every explorer and keep its value text in step with its readout.
SCRIPT = r"""
(function () {
  function label(handle) {
    const box = handle.closest('.widget-slider');
    if (!box) return;
    const name = (box.querySelector('.widget-label') || {}).textContent || '';
    const readout = box.querySelector('.widget-readout');
    const value = readout ? (readout.textContent || readout.value || '').trim() : '';
    if (name && handle.getAttribute('aria-label') !== name.trim()) handle.setAttribute('aria-label', name.trim());
    if (value && handle.getAttribute('aria-valuetext') !== value) handle.setAttribute('aria-valuetext', value);
    if (readout && name && !readout.getAttribute('aria-label')) {  // an editable readout: type a value
      readout.setAttribute('role', 'textbox');
      readout.setAttribute('aria-label', name.trim() + ', type a value');
    }
  }
  const FIGURE = 'The explorer\'s figure: roll, pitch and yaw against Vicon, each estimate\'s tilt error, the mean ' +
                 'tilt error against alpha and the rig as four boxes; its numbers are in the readout above.';
  function all() {
    document.querySelectorAll('.widget-slider .noUi-handle').forEach(label);
    document.querySelectorAll('.alohamora-explorer .jupyter-matplotlib-canvas-div').forEach(function (div) {
      if (!div.getAttribute('aria-label')) { div.setAttribute('role', 'img'); div.setAttribute('aria-label', FIGURE); }
    });
  }
  if (!window.__alohamoraA11y) {
    window.__alohamoraA11y = new MutationObserver(all);
    window.__alohamoraA11y.observe(document.body, {subtree: true, childList: true, characterData: true,
                                                   attributes: true, attributeFilter: ['aria-valuetext']});
  }
  all();
})();
"""


def helpers():
    """A hidden output widget that runs :data:`SCRIPT`, and an HTML widget carrying :data:`STYLE`."""
    import ipywidgets as w

    script = w.Output(layout=w.Layout(display="none"))
    script.outputs = ({"output_type": "display_data", "data": {"application/javascript": SCRIPT, "text/plain": ""},
                       "metadata": {}},)
    return [w.HTML(STYLE, layout=w.Layout(display="none")), script]
