"""What the explorer adds for keyboards and screen readers that ipywidgets 8 and ipympl do not give.

ipywidgets' sliders are noUiSlider handles (``role="slider"``, reachable with Tab, moved
with the arrow keys) with no accessible name, and a selection slider's handle announces
its index ("8"), not its value ("0.960"); its readout can be edited but ignores what is
typed. ipympl's figure takes the focus and swallows every key (Tab included: a keyboard
trap), and in JupyterLab the arrow keys on a control reach the notebook, which moves to
another cell. :func:`script`, run by the front end beside the explorer:

- names every slider handle after its slider and gives it the model's value as its text
  (the selection slider's label at the handle's index; never what is being typed);
- makes each readout a number box that works: a typed value sets the slider (a selection
  slider goes to the nearest of its values, and says so), a value out of range or not a
  number is refused in words in the explorer's message line, and the box shows the
  model's value again;
- keeps the keys of the explorer's controls inside the explorer (JupyterLab's notebook
  shortcuts never see an arrow key pressed on the data set's list), and keeps every key
  from the figure, which takes none: Tab and Shift+Tab leave it, Escape leaves it too.

:data:`STYLE` draws a visible focus ring on every control and underlines the page's links
(so that they do not stand out by colour alone).
"""
from __future__ import annotations

import json

#: CSS for the explorer's page: a focus ring on every control, links underlined.
STYLE = """<style>
.alohamora-explorer :focus-visible, .alohamora-explorer .noUi-handle:focus,
.alohamora-explorer .widget-readout:focus {
  outline: 3px solid #1a4fa0 !important; outline-offset: 2px; }
.jp-RenderedHTMLCommon a[href], .jp-RenderedMarkdown a[href] { text-decoration: underline !important; }
.alohamora-play::before { content: "\\25B6\\00a0" / ""; }
.alohamora-play.mod-active::before { content: "\\25A0\\00a0" / ""; }
</style>"""

#: The play button's class: its symbol (▶ to play, ■ to pause) is drawn by :data:`STYLE`, out of its name.
PLAY = "alohamora-play"

#: Classes of a widget's static view and of the live widget shown after it (:func:`.notebook.show_live`).
STATIC, LIVE = "alohamora-static", "alohamora-live"
#: CSS beside a widget's static view, in a notebook: the static view shows until the live widget after it is
#: drawn, then hides; the widget's output hides while it holds no live widget (a saved notebook reopened
#: without its kernel, where the front end would say that the widget's model is gone).
STATIC_STYLE = f"""<style>
.jp-OutputArea-child:has(.{STATIC}):has(+ .jp-OutputArea-child .{LIVE}),
.jp-OutputArea-child:has(.{STATIC}) + .jp-OutputArea-child:not(:has(.{LIVE})) {{ display: none; }}
</style>"""

#: The class of the explorer's message line (a live region the script writes a refused entry into).
MESSAGE = "alohamora-message"

_SCRIPT = r"""
(function () {
  const CHOICES = __CHOICES__;  // a selection slider's name -> its values' labels, by index
  const KEEP_OUT = ['Tab', 'Escape'];  // keys a control of the explorer lets the page have

  function nameOf(box) { return ((box.querySelector('.widget-label') || {}).textContent || '').trim(); }
  function parts(el) {
    const box = el.closest('.widget-slider');
    if (!box) return null;
    return {box: box, name: nameOf(box), handle: box.querySelector('.noUi-handle'),
            track: box.querySelector('.noUi-target'), readout: box.querySelector('.widget-readout')};
  }
  const shown = new WeakMap();  // readout -> the model's value as last shown (while it is not being edited)
  function modelText(p) {
    const labels = CHOICES[p.name];
    const index = p.handle && p.handle.getAttribute('aria-valuenow');
    if (labels && index !== null) return labels[Math.round(Number(index))] || '';
    if (!p.readout) return '';
    if (p.readout !== document.activeElement) shown.set(p.readout, (p.readout.textContent || '').trim());
    const last = shown.get(p.readout) || '', places = (last.split('.')[1] || '').length;
    return index === null ? last : Number(index).toFixed(places);  // the slider's own value, as the box shows it
  }
  function label(handle) {
    const p = parts(handle);
    if (!p || !p.name) return;
    const value = modelText(p);
    if (handle.getAttribute('aria-label') !== p.name) handle.setAttribute('aria-label', p.name);
    if (value && handle.getAttribute('aria-valuetext') !== value) handle.setAttribute('aria-valuetext', value);
    if (p.readout && p.readout.getAttribute('role') !== 'textbox') {
      p.readout.setAttribute('role', 'textbox');
      p.readout.setAttribute('aria-label', p.name + ', type a value and press Enter');
    }
  }
  function say(el, text) {
    const line = el.closest('.alohamora-explorer').querySelector('.__MESSAGE__');
    if (line) line.textContent = text;
  }
  // A typed value: refused in words, or set on the slider; true when the script took it (ipywidgets not to).
  function entry(readout) {
    const p = parts(readout);
    if (!p || !p.track) return false;
    const before = modelText(p), text = (readout.textContent || '').trim();
    if (text === before) return false;
    const labels = CHOICES[p.name];
    const values = labels ? labels.map(parseFloat) : null;
    const lo = labels ? values[0] : Number(p.handle.getAttribute('aria-valuemin'));
    const hi = labels ? values[values.length - 1] : Number(p.handle.getAttribute('aria-valuemax'));
    const number = /^[-+]?(\d+\.?\d*|\.\d+)(e[-+]?\d+)?(\s*s)?$/i.test(text) ? parseFloat(text) : NaN;
    const range = labels ? labels[0] + ' to ' + labels[labels.length - 1] : lo + ' to ' + hi;
    if (!(number >= Math.min(lo, hi) && number <= Math.max(lo, hi))) {
      readout.textContent = before;
      say(readout, p.name + ': "' + text + '" refused: type a number from ' + range + '.');
      return true;
    }
    if (!labels) { say(readout, ''); return false; }  // ipywidgets' own handler sets the model
    let best = 0;
    values.forEach(function (v, i) { if (Math.abs(v - number) < Math.abs(values[best] - number)) best = i; });
    p.track.noUiSlider.set(best);  // as a slide: the slider sets the model
    readout.textContent = labels[best];
    say(readout, values[best] === number ? '' :
        p.name + ': ' + text + ' is not on the slider; set to the nearest value, ' + labels[best] + '.');
    return true;
  }
  function keydown(event) {  // the explorer's own listener, in the capture phase
    const t = event.target;
    if (t.closest('.jupyter-matplotlib-canvas-div')) {  // the figure takes no keys
      event.stopPropagation();
      if (event.key === 'Escape') t.blur();
      return;
    }
    if (t.classList.contains('widget-readout') && event.key === 'Enter') {
      event.preventDefault();  // no line break in the box
      if (entry(t)) event.stopPropagation();  // taken here: else ipywidgets' handler sets a time typed in range
    }
  }
  function keyup(event) {
    if (event.target.closest('.jupyter-matplotlib-canvas-div')) event.stopPropagation();
  }
  function contain(event) {  // in the bubble phase: the notebook's shortcuts never see a control's keys
    const modified = event.ctrlKey || event.metaKey || event.altKey || (event.shiftKey && event.key === 'Enter');
    if (!modified && KEEP_OUT.indexOf(event.key) < 0) event.stopPropagation();
  }
  function blur(event) {
    if (event.target.classList && event.target.classList.contains('widget-readout')) entry(event.target);
  }
  const FIGURE = 'The explorer\'s figure: roll, pitch and yaw against Vicon, each estimate\'s tilt error, the mean ' +
                 'tilt error against alpha and the rig as four boxes; its numbers are in the readout above.';
  function all() {
    document.querySelectorAll('.widget-slider .noUi-handle').forEach(label);
    document.querySelectorAll('.alohamora-explorer').forEach(function (box) {
      if (box.__alohamoraKeys) return;
      box.__alohamoraKeys = true;
      box.addEventListener('keydown', keydown, true);
      box.addEventListener('keyup', keyup, true);
      box.addEventListener('keydown', contain, false);
      box.addEventListener('keypress', contain, false);
      box.addEventListener('blur', blur, true);
    });
    document.querySelectorAll('.alohamora-explorer .jupyter-matplotlib-canvas-div').forEach(function (div) {
      if (!div.getAttribute('aria-label')) { div.setAttribute('role', 'img'); div.setAttribute('aria-label', FIGURE); }
    });
  }
  if (window.__alohamoraA11y) window.__alohamoraA11y.disconnect();
  window.__alohamoraA11y = new MutationObserver(all);
  window.__alohamoraA11y.observe(document.body, {subtree: true, childList: true, characterData: true,
                                                 attributes: true, attributeFilter: ['aria-valuenow', 'aria-valuetext']});
  all();
})();
"""


def script(choices: dict[str, list[str]] | None = None) -> str:
    """The JavaScript run beside the explorer; ``choices`` maps a selection slider's description to the labels
    of its values, in order (what a typed number is matched against)."""
    return _SCRIPT.replace("__CHOICES__", json.dumps(choices or {})).replace("__MESSAGE__", MESSAGE)


def helpers(choices: dict[str, list[str]] | None = None):
    """A hidden HTML widget carrying :data:`STYLE` and a hidden output widget that runs :func:`script`."""
    import ipywidgets as w

    run = w.Output(layout=w.Layout(display="none"))
    run.outputs = ({"output_type": "display_data", "metadata": {},
                    "data": {"application/javascript": script(choices), "text/plain": ""}},)
    return [w.HTML(STYLE, layout=w.Layout(display="none")), run]


def message_line():
    """The explorer's message line: an empty live region where a refused entry is said in words."""
    import ipywidgets as w

    return w.HTML(f"<span class='{MESSAGE}' role='status' aria-live='polite' style='font-size:12px'></span>",
                  layout=w.Layout(width="auto"))
