"""The dashboard's page: controls, Bokeh figures fed by column data sources, and callbacks.

Every control sets one scenario key (:mod:`cargoride.dashboard.design`). A change re-simulates
the design and replaces the data of the figures' sources, so that only the new arrays travel to
the browser (docs/dashboard.md). A refused value shows the scenario reader's message under its
control and keeps the last good result on the page.
"""

from __future__ import annotations

import html
import io
import math
import tempfile
import threading
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any, Literal

import numpy as np
import panel as pn
from bokeh.models import ColumnDataSource, LinearColorMapper
from bokeh.palettes import Category10_10, RdYlGn11
from bokeh.plotting import figure

from cargoride.cargo.kinematics import AXES
from cargoride.cargo.profiles import standard_profiles
from cargoride.control import LAWS
from cargoride.dashboard.design import (
    FILE_CARGO,
    FRAGILITY,
    ROAD_TYPES,
    Evaluation,
    SearchOutcome,
    apply,
    describe_scenario,
    design_search,
    evaluate,
    get_value,
    monte_carlo,
    monte_carlo_table,
    read_design,
)
from cargoride.errors import CargorideError, InputError
from cargoride.metrics import ITEM_AXES
from cargoride.presets.paper import LAYOUTS
from cargoride.presets.registry import VEHICLE_PRESETS
from cargoride.results import cargo_rows, write_cargo_table
from cargoride.scenario import ROAD_SPECS, scenario_toml
from cargoride.vehicle.assembly import GRAVITY

NO_PROFILE = "none"
ISO_K = "k"
MARGIN_RANGE = {"dB": 12.0, "g": 0.5}
"""Half-width of the top view's colour scale: red at -range, green at +range."""
WIDGET_WIDTH = 280
HISTORY_POINTS = 800
"""Points per line of a time-history figure (:func:`envelope`); the tables use every sample."""
PLOT: dict[str, Any] = {
    "height": 260, "sizing_mode": "stretch_width", "tools": "pan,wheel_zoom,box_zoom,reset",
}  # fmt: skip


def _float(key: str, label: str, **kw: Any) -> pn.widgets.FloatInput:
    return pn.widgets.FloatInput(name=label, width=WIDGET_WIDTH, css_classes=[_css(key)], **kw)


def _css(key: str) -> str:
    """The CSS class of the control of ``key`` (``road.speed`` -> ``cr-road-speed``)."""
    return "cr-" + key.replace(".", "-").replace("_", "-")


class Dashboard:
    """One browser session's page for the scenario dict ``base`` (read from ``source``)."""

    def __init__(self, base: dict[str, Any], source: str, base_dir: str) -> None:
        self.base, self.source, self.base_dir = base, source, base_dir
        self.last: Evaluation | None = None
        self.pinned: Evaluation | None = None
        self.runs = 0
        self.renders = 0
        self._loading = False
        self.controls = self._controls()
        self._set_controls()
        self.errors = {key: self._error_pane(key) for key in self.controls}
        self.file = pn.widgets.TextInput(
            name="scenario file (Enter loads it)", placeholder="path/to/scenario.toml",
            width=WIDGET_WIDTH, css_classes=["cr-scenario-file"],
        )  # fmt: skip
        self.file_error = self._error_pane("scenario-file")
        self.file.param.watch(lambda event: self.load(event.new) if event.new else None, "value")
        self.title = pn.pane.Markdown(_title(source))
        self.status = pn.pane.HTML("", css_classes=["cr-status"], sizing_mode="stretch_width")
        self.general_error = pn.pane.HTML(
            "", css_classes=["cr-error-general"], visible=False, styles={"color": "#b00020"}
        )
        self.axis = pn.widgets.RadioButtonGroup(
            name="axis", options=list(ITEM_AXES), value="z", css_classes=["cr-axis"]
        )
        self.axis.param.watch(lambda _: self.render(), "value")
        self._figures()
        self.table = pn.pane.HTML("", css_classes=["cr-table"], sizing_mode="stretch_width")
        self.pinned_table = pn.pane.HTML("", css_classes=["cr-pinned-table"])
        self._compare_buttons()
        self._exports()
        self._monte_carlo_panel()
        self._search_panel()
        for key, widget in self.controls.items():
            event = "value_throttled" if isinstance(widget, pn.widgets.FloatSlider) else "value"
            widget.param.watch(partial(self._changed, key), event)
        self._show_road_fields()
        self.update()
        self.layout = self._layout()

    # -- controls ------------------------------------------------------------------------------

    def _controls(self) -> dict[str, Any]:
        select = pn.widgets.Select
        controls: dict[str, Any] = {
            "vehicle.preset": select(name="vehicle preset", options=list(VEHICLE_PRESETS)),
            "vehicle.layout": select(name="cargo layout", options=list(LAYOUTS)),
            FRAGILITY: _float(FRAGILITY, "fragility of every item [g] (empty: none)"),
            "cargo.profile": select(
                name="test profile (PSD, margins)", options=[NO_PROFILE, *standard_profiles()]
            ),
            "road.type": select(name="road type", options=list(ROAD_TYPES)),
            "road.class": select(name="ISO 8608 class (or k)", options=[ISO_K, *"ABCDEFGH"]),
            "road.k": _float("road.k", "ISO 8608 roughness k [-]"),
            "road.seed": pn.widgets.IntInput(
                name="road seed", width=WIDGET_WIDTH, css_classes=[_css("road.seed")]
            ),
            "road.speed": _float("road.speed", "speed [m/s]"),
            "road.height": _float("road.height", "bump / wave height [m]"),
            "road.length": _float("road.length", "bump length [m]"),
            "road.wavelength": _float("road.wavelength", "wavelength [m]"),
            "road.amplitude": _float("road.amplitude", "rig amplitude [m]"),
            "road.frequency": _float("road.frequency", "rig frequency [Hz]"),
            "current": pn.widgets.FloatSlider(
                name="damper current [A] (law constant)", start=0.0, end=2.0, step=0.05,
                width=WIDGET_WIDTH, css_classes=[_css("current")],
            ),
            "control.law": select(name="control law", options=list(LAWS)),
            "control.i_max": _float("control.i_max", "I_max [A] (empty: damper's max)"),
            "control.c_sky": _float("control.c_sky", "c_sky [N s/m] (skyhook_continuous)"),
            "control.f_ref": _float("control.f_ref", "F_ref [N] (skyhook_continuous)"),
            "control.alpha": _float("control.alpha", "alpha [-] (hybrid)"),
            "control.crossover": _float("control.crossover", "crossover [rad/s] (sh_add)"),
            "control.rate": _float("control.rate", "controller rate [Hz]"),
            "vehicle.secondary.spring_stiffness": _float(
                "vehicle.secondary.spring_stiffness", "spring rate, each corner [N/m]"
            ),
            "damper.force_scale": _float(
                "damper.force_scale", "damper force scale [-] (0.1: sized for this pallet)"
            ),
            "duration": _float("duration", "duration [s]"),
        }  # fmt: skip
        for key, widget in controls.items():
            if isinstance(widget, pn.widgets.Select):
                widget.width = WIDGET_WIDTH
                widget.css_classes = [_css(key)]
        return controls

    def _set_controls(self) -> None:
        """Every control to the value of :attr:`base` (a file's value or the default)."""
        base = self.base
        self.controls["vehicle.layout"].options = [
            *LAYOUTS, *([FILE_CARGO] if "cargo" in base.get("vehicle", {}) else [])
        ]  # fmt: skip
        road_type = base.get("road", {}).get("type", "bump")
        self.controls["road.type"].options = [
            *ROAD_TYPES, *([road_type] if road_type not in ROAD_TYPES else [])
        ]  # fmt: skip
        for key, widget in self.controls.items():
            value = get_value(base, key)
            if key == "cargo.profile":
                value = NO_PROFILE if value is None else value
            elif key == "road.class":
                value = ISO_K if value is None else value
            elif key == "current":
                value = float(value[0] if isinstance(value, list) else value)
            if value is not None or isinstance(widget, pn.widgets.FloatInput):
                widget.value = value

    def load(self, path: str) -> None:
        """Start again from the scenario file ``path``: every control takes its value; a bad
        file shows its error under the file control and changes nothing."""
        try:
            self.base, self.source, self.base_dir = read_design(path)
        except CargorideError as error:
            with pn.io.hold():
                self.clear_errors()
                self.file_error.object = _message(error)
                self.file_error.visible = True
            return
        self._loading = True
        try:
            self._set_controls()
        finally:
            self._loading = False
        self.title.object = _title(self.source)
        self._show_road_fields()
        self.update()

    def _error_pane(self, key: str) -> pn.pane.HTML:
        return pn.pane.HTML(
            "", css_classes=["cr-error", f"{_css(key)}-error"], visible=False,
            styles={"color": "#b00020"}, width=WIDGET_WIDTH,
        )  # fmt: skip

    def values(self) -> dict[str, Any]:
        """The controls' values as scenario keys (hidden road fields left out)."""
        values: dict[str, Any] = {}
        road_type = self.controls["road.type"].value
        valid = self._road_keys(road_type)
        for key, widget in self.controls.items():
            value = widget.value
            if key.startswith("road.") and key != "road.type" and key not in valid:
                continue
            if key == "cargo.profile":
                value = None if value == NO_PROFILE else value
            elif key == "road.class":
                value = None if value == ISO_K else value
            elif key == "road.k" and self.controls["road.class"].value != ISO_K:
                value = None
            elif isinstance(widget, pn.widgets.FloatInput) and value is not None:
                value = float(value)  # the browser sends -1 for -1.0
            values[key] = value
        return values

    @staticmethod
    def _road_keys(road_type: str) -> set[str]:
        spec = ROAD_SPECS[road_type]
        return {f"road.{f.alias or name}" for name, f in spec.model_fields.items()}

    def _show_road_fields(self) -> None:
        valid = self._road_keys(self.controls["road.type"].value)
        for key, widget in self.controls.items():
            if key.startswith("road.") and key != "road.type":
                widget.visible = key in valid

    def _changed(self, key: str, _event: Any) -> None:
        if self._loading:
            return
        if key == "road.type":
            self._show_road_fields()
        self.update()

    # -- running ----------------------------------------------------------------------------------

    def update(self) -> None:
        """Simulate the controls' design; show it, or the error next to its control."""
        try:
            evaluation = evaluate(apply(self.base, self.values()), self.source, self.base_dir)
        except CargorideError as error:
            self.show_error(error)
            return
        self.last = evaluation
        self.runs += 1
        with pn.io.hold():
            self.clear_errors()
            self.render()

    def show_error(self, error: CargorideError) -> None:
        """The error's message (as ``cargoride run`` prints it) under the control it names,
        or above the figures; the figures keep the last good result."""
        text = _message(error)
        key = self._control_of(error)
        with pn.io.hold():
            self.clear_errors()
            if key is None:
                self.general_error.object = text
                self.general_error.visible = True
            else:
                self.errors[key].object = text
                self.errors[key].visible = True

    def _control_of(self, error: CargorideError) -> str | None:
        """The control whose value ``error`` names (``secondary.spring_stiffness[fl]`` ->
        ``vehicle.secondary.spring_stiffness``), or None."""
        if not isinstance(error, InputError):
            return None
        field = error.field.split("[")[0]
        if "fragility" in field:
            return FRAGILITY
        for key in self.controls:
            if key == field or key.endswith(f".{field}") or field.startswith(f"{key}."):
                return key
        if field.startswith("road.class") or field.startswith("road.k"):
            return "road.k"
        return None

    def clear_errors(self) -> None:
        for pane in (*self.errors.values(), self.general_error, self.file_error):
            pane.object = ""
            pane.visible = False

    # -- figures -------------------------------------------------------------------------------

    def _figures(self) -> None:
        def lines() -> ColumnDataSource:
            return ColumnDataSource({"xs": [], "ys": [], "color": [], "name": []})

        self.sources: dict[str, ColumnDataSource] = {}
        self.pinned_sources: dict[str, ColumnDataSource] = {}
        specs: dict[str, tuple[str, str, Literal["linear", "log"]]] = {
            "acc": ("item acceleration [g]", "time [s]", "linear"),
            "pallet": ("pallet heave [mm], pitch and roll [mrad]", "time [s]", "linear"),
            "psd": ("item PSD [g^2/Hz] and test profile", "frequency [Hz]", "log"),
            "srs": ("item SRS, maximax [g]", "natural frequency [Hz]", "log"),
            "stroke": ("damper stroke [mm]", "time [s]", "linear"),
            "current": ("damper current [A]", "time [s]", "linear"),
        }
        self.plots: dict[str, Any] = {}
        for name, (title, x_label, scale) in specs.items():
            plot = figure(
                title=title, x_axis_label=x_label, x_axis_type=scale, y_axis_type=scale, **PLOT
            )
            self.sources[name], self.pinned_sources[name] = lines(), lines()
            plot.multi_line(
                "xs", "ys", source=self.sources[name], line_color="color", legend_field="name",
                line_width=1.5,
            )  # fmt: skip
            plot.multi_line(
                "xs", "ys", source=self.pinned_sources[name], line_color="color",
                line_dash="dashed", line_alpha=0.6, line_width=1.2,
            )  # fmt: skip
            plot.legend.click_policy = "hide"
            plot.legend.label_text_font_size = "8pt"
            self.plots[name] = plot
        self.profile_source = ColumnDataSource({"x": [], "y": []})
        self.plots["psd"].line(
            "x", "y", source=self.profile_source, line_color="black", line_width=2.5,
            legend_label="test profile",
        )  # fmt: skip
        top = figure(
            title="top view: items coloured by their margin", x_axis_label="x [m] (forward)",
            y_axis_label="y [m] (left)", match_aspect=True, height=300,
            sizing_mode="stretch_width", tools="hover,reset",
            tooltips=[("item", "@name"), ("margin", "@label")],
        )  # fmt: skip
        self.pallet_source = ColumnDataSource({"x": [0.0], "y": [0.0], "w": [0.0], "h": [0.0]})
        top.rect(
            "x", "y", "w", "h", source=self.pallet_source, fill_color="#dddddd",
            line_color="black",
        )  # fmt: skip
        self.mapper = LinearColorMapper(palette=list(reversed(RdYlGn11)), low=-1.0, high=1.0)
        self.items_source = ColumnDataSource(
            {"x": [], "y": [], "w": [], "h": [], "margin": [], "name": [], "label": []}
        )
        top.rect(
            "x", "y", "w", "h", source=self.items_source, line_color="black",
            fill_color={"field": "margin", "transform": self.mapper},
        )  # fmt: skip
        top.text(
            "x", "y", text="label", source=self.items_source, text_align="center",
            text_baseline="middle", text_font_size="9pt",
        )  # fmt: skip
        self.plots["top"] = top

    def render(self) -> None:
        """Put the last good result (and the pinned one, dashed) into the figures and tables."""
        if self.last is None:
            return
        with pn.io.hold():
            self._fill(self.sources, self.last, pinned=False)
            if self.pinned is not None:
                self._fill(self.pinned_sources, self.pinned, pinned=True)
            else:
                for source in self.pinned_sources.values():
                    source.data = {"xs": [], "ys": [], "color": [], "name": []}
            self._fill_profile(self.last)
            self._fill_top(self.last)
            self.table.object = _table_html(self.last, "current design")
            self.pinned_table.object = (
                "" if self.pinned is None else _table_html(self.pinned, "pinned design")
            )
            pinned = "" if self.pinned is None else describe_scenario(self.pinned.data)
            self.pinned_label.object = pinned and f"pinned: {html.escape(pinned)} (dashed lines)"
            seconds = self.last.seconds
            self.renders += 1
            self.status.object = (
                f'<span data-run="{self.runs}" data-render="{self.renders}">run {self.runs}: '
                f"{describe_scenario(self.last.data)}"
                f" - simulated and analysed in {1e3 * seconds:.0f} ms</span>"
            )

    def _fill(self, sources: dict[str, ColumnDataSource], ev: Evaluation, pinned: bool) -> None:
        data = ev.result.data
        time = data["time"].values
        k = ITEM_AXES.index(self.axis.value)
        items = [str(i) for i in data["cargo_item"].values]
        suffix = " (pinned)" if pinned else ""
        colours = Category10_10

        def put(name: str, xs: list, ys: list, names: list[str]) -> None:
            sources[name].data = {
                "xs": xs, "ys": ys, "color": [colours[i % 10] for i in range(len(ys))],
                "name": [n + suffix for n in names],
            }  # fmt: skip

        def history(name: str, values: np.ndarray, names: list[str]) -> None:
            t, shown = envelope(time, values)
            put(name, list(t), list(shown), names)

        history("acc", data["acc"].values[:, k, :] / GRAVITY, items)
        pallet = np.array([1e3 * data[name].values for name in ("z_p", "theta_p", "phi_p")])
        history("pallet", pallet, ["heave z_p", "pitch theta_p", "roll phi_p"])
        frequency = ev.psd["frequency"].values
        keep = frequency > 0
        psd = ev.psd["psd"].values[:, k, :]
        put("psd", [frequency[keep]] * len(items), [p[keep] for p in psd], items)
        srs_f = ev.srs["frequency"].values
        put("srs", [srs_f] * len(items), list(ev.srs["maximax"].values[:, k, :]), items)
        dampers = [str(d) for d in data["damper"].values]
        history("stroke", 1e3 * data["damper_stroke"].values.T, dampers)
        history("current", data["damper_current"].values.T, dampers)

    def _fill_profile(self, ev: Evaluation) -> None:
        profile = ev.profile
        axis = AXES[ITEM_AXES.index(self.axis.value)]
        title = self.plots["psd"].title
        if profile is None or (axis not in profile.axes and "envelope" not in profile.axes):
            self.profile_source.data = {"x": [], "y": []}
            title.text = (
                "item PSD [g^2/Hz] (no test profile chosen)"
                if profile is None
                else f"item PSD [g^2/Hz]; the profile has no {axis} axis"
            )
            return
        title.text = "item PSD [g^2/Hz] and test profile"
        line = profile.for_axis(axis)
        self.profile_source.data = {"x": list(line.frequency), "y": list(line.density)}

    def _fill_top(self, ev: Evaluation) -> None:
        length, width = ev.pallet
        self.pallet_source.data = {"x": [0.0], "y": [0.0], "w": [length], "h": [width]}
        margins = ev.margins()
        unit = ev.margin_unit
        span = MARGIN_RANGE[unit]
        self.mapper.low, self.mapper.high = -span, span
        names, xs, ys, ws, hs = zip(*ev.items, strict=True) if ev.items else ([],) * 5
        values = [margins.get(n, math.nan) for n in names]
        labels = [
            f"{n}: {v:+.3g} {unit}" if math.isfinite(v) else f"{n}: no margin"
            for n, v in zip(names, values, strict=True)
        ]
        self.items_source.data = {
            "x": list(xs), "y": list(ys), "w": list(ws), "h": list(hs),
            "margin": [v if math.isfinite(v) else 0.0 for v in values],
            "name": list(names), "label": labels,
        }  # fmt: skip

    # -- compare and export -------------------------------------------------------------------

    def _compare_buttons(self) -> None:
        self.pin = pn.widgets.Button(name="pin this design", css_classes=["cr-pin"])
        self.unpin = pn.widgets.Button(name="unpin", css_classes=["cr-unpin"])
        self.pinned_label = pn.pane.HTML("", css_classes=["cr-pinned-label"])

        def pin(_: Any) -> None:
            self.pinned = self.last
            self.render()

        def unpin(_: Any) -> None:
            self.pinned = None
            self.render()

        self.pin.on_click(pin)
        self.unpin.on_click(unpin)

    def _exports(self) -> None:
        def toml() -> io.BytesIO:
            assert self.last is not None
            return io.BytesIO(scenario_toml(self.last.data, self.base_dir).encode())

        def written(name: str, write: Callable[[Path], Any]) -> io.BytesIO:
            with tempfile.TemporaryDirectory() as folder:
                path = Path(folder) / name
                write(path)
                return io.BytesIO(path.read_bytes())

        def netcdf() -> io.BytesIO:
            assert self.last is not None
            return written("results.nc", self.last.result.save)

        def csv() -> io.BytesIO:
            assert self.last is not None
            cargo = self.last.cargo
            return written("cargo.csv", lambda path: write_cargo_table(path, cargo))

        self.downloads = [
            pn.widgets.FileDownload(
                callback=callback, filename=name, label=f"export {name}", embed=False,
                css_classes=[f"cr-export-{name.split('.')[-1]}"], button_type="default",
            )  # fmt: skip
            for callback, name in ((toml, "scenario.toml"), (netcdf, "results.nc"),
                                   (csv, "cargo.csv"))
        ]  # fmt: skip

    # -- Monte Carlo in the background ------------------------------------------------------------

    def _monte_carlo_panel(self) -> None:
        self.mc_seeds = pn.widgets.IntInput(
            name="seeds", value=200, start=1, width=100, css_classes=["cr-mc-seeds"]
        )
        self.mc = BackgroundPanel("mc", "run Monte Carlo", self.start_monte_carlo)

    def start_monte_carlo(self) -> None:
        """Run the last good design over ``seeds`` road seeds in a thread; the page stays live
        and shows the progress; cancel stops after the running chunk."""
        if self.last is None or self.mc.busy():
            return
        scenario = self.last.scenario
        if scenario.road.type != "iso8608":
            self.mc.result.object = (
                "a Monte Carlo varies the ISO 8608 road seed: choose road type iso8608"
            )
            return
        seeds = list(range(int(self.mc_seeds.value or 1)))
        self.mc.run(
            self._later(pn.state.curdoc), f"running {len(seeds)} seeds ...",
            lambda progress, cancelled: monte_carlo(scenario, seeds, progress, cancelled),
            self._mc_done,
        )  # fmt: skip

    def _mc_done(self, metrics: Any, message: str) -> None:
        if metrics is None:
            self.mc.result.object = message or "cancelled before the first chunk"
            return
        n = metrics.sizes["case"]
        cancelled = " (cancelled)" if self.mc.cancelled.is_set() else ""
        rows = "".join(
            f'<tr><td>{name}</td><td>{unit}</td><td data-metric="{name}" data-stat="mean">'
            f'{mean:.4g}</td><td data-metric="{name}" data-stat="std">{std:.4g}</td>'
            f'<td data-metric="{name}" data-stat="p95">{p95:.4g}</td></tr>'
            for name, unit, mean, std, p95 in monte_carlo_table(metrics)
        )
        self.mc.result.object = (
            f'<p data-cases="{n}">{n} seeds done{cancelled}</p><table class="cr-mc-table">'
            "<tr><th>metric</th><th>unit</th><th>mean</th><th>std</th><th>95th pct</th></tr>"
            f"{rows}</table>"
        )

    # -- design search in the background ----------------------------------------------------------

    def _search_panel(self) -> None:
        self.ds_generations = pn.widgets.IntInput(
            name="generations", value=8, start=1, end=200, width=100,
            css_classes=["cr-ds-generations"],
        )  # fmt: skip
        self.ds = BackgroundPanel("ds", "search design", self.start_search)
        self.ds_apply = pn.widgets.Button(
            name="apply the best", disabled=True, css_classes=["cr-ds-apply"]
        )
        self._ds_best: dict[str, float] | None = None
        self.ds_apply.on_click(lambda _: self.apply_best())

    def start_search(self) -> None:
        """Search the damper force scale and spring rate around the last good design in a
        thread (:func:`cargoride.dashboard.design.design_search`); cancel stops after the
        running generation and keeps the best so far."""
        if self.last is None or self.ds.busy():
            return
        data, generations = dict(self.last.data), int(self.ds_generations.value or 1)
        self.ds_apply.disabled = True
        self.ds.run(
            self._later(pn.state.curdoc), f"searching {generations} generations ...",
            lambda progress, cancelled: design_search(
                data, self.source, self.base_dir, generations, progress=progress,
                cancelled=cancelled,
            ),
            self._ds_done,
        )  # fmt: skip

    def _ds_done(self, outcome: SearchOutcome | None, message: str) -> None:
        if outcome is None:
            self.ds.result.object = message
            return
        stopped = " (cancelled)" if outcome.cancelled else ""
        head = f"<p>{outcome.generations} generation(s){stopped}; {outcome.objective}"
        if outcome.best is None:
            self.ds.result.object = head + ": no design kept the limits</p>"
            return
        self._ds_best = outcome.best
        better = outcome.best_value < outcome.start_value
        self.ds_apply.disabled = not better
        verdict = "better than" if better else "no better than"
        rows = "".join(
            f"<tr><td>{key}</td><td data-design='start'>{outcome.start[key]:.4g}</td>"
            f"<td data-design='best'>{value:.4g}</td></tr>"
            for key, value in outcome.best.items()
        )
        self.ds.result.object = (
            f"{head}: best <b data-value='best'>{outcome.best_value:.4g}</b> {outcome.units}, "
            f"{verdict} the page's <span data-value='start'>{outcome.start_value:.4g}</span> "
            f"{outcome.units}</p><table class='cr-ds-table'><tr><th>control</th>"
            f"<th>page</th><th>best</th></tr>{rows}</table>"
        )

    def apply_best(self) -> None:
        """Set the controls to the best design of the last search (the page re-runs)."""
        if self._ds_best is None:
            return
        for key, value in self._ds_best.items():
            self.controls[key].value = float(f"{value:.4g}")

    @staticmethod
    def _later(document: Any) -> Callable[..., None]:
        """A function that runs ``function(*args)`` in the page's next tick (now without one)."""

        def later(function: Callable[..., None], *args: Any) -> None:
            if document is None:
                function(*args)
            else:
                document.add_next_tick_callback(partial(function, *args))

        return later

    # -- page ------------------------------------------------------------------------------------

    def _layout(self) -> pn.Row:
        def control(key: str) -> pn.Column:
            return pn.Column(self.controls[key], self.errors[key], margin=0)

        groups = {
            "design": ["vehicle.preset", "vehicle.layout", FRAGILITY, "cargo.profile"],
            "road": [k for k in self.controls if k.startswith("road.")],
            "dampers and springs": [
                "current",
                "control.law",
                "control.i_max",
                "control.c_sky",
                "control.f_ref",
                "control.alpha",
                "control.crossover",
                "control.rate",
                "vehicle.secondary.spring_stiffness",
                "damper.force_scale",
            ],  # fmt: skip
            "run": ["duration"],
        }
        sidebar = pn.Column(width=WIDGET_WIDTH + 30, scroll=True, height=900)
        sidebar.extend([self.title, self.file, self.file_error])
        for title, keys in groups.items():
            sidebar.append(pn.pane.Markdown(f"#### {title}"))
            sidebar.extend(control(key) for key in keys)
        compare = pn.Row(self.pin, self.unpin, *self.downloads)
        plots = self.plots
        main = pn.Column(
            self.status, self.general_error, compare, self.pinned_label,
            pn.Row(pn.pane.Markdown("item axis:"), self.axis),
            pn.Row(self.table, self.pinned_table, sizing_mode="stretch_width"),
            pn.Row(pn.pane.Bokeh(plots["acc"]), pn.pane.Bokeh(plots["pallet"]),
                   sizing_mode="stretch_width"),
            pn.Row(pn.pane.Bokeh(plots["psd"]), pn.pane.Bokeh(plots["srs"]),
                   sizing_mode="stretch_width"),
            pn.Row(pn.pane.Bokeh(plots["stroke"]), pn.pane.Bokeh(plots["current"]),
                   sizing_mode="stretch_width"),
            pn.Row(pn.pane.Bokeh(plots["top"]), sizing_mode="stretch_width"),
            pn.pane.Markdown("#### Monte Carlo over road seeds (ISO 8608 road)"),
            pn.Row(self.mc_seeds, self.mc.start, self.mc.cancel, self.mc.progress),
            self.mc.result,
            pn.pane.Markdown("#### Design search (damper force scale, spring rate)"),
            pn.Row(self.ds_generations, self.ds.start, self.ds.cancel, self.ds_apply,
                   self.ds.progress),
            self.ds.result,
            sizing_mode="stretch_width",
        )  # fmt: skip
        return pn.Row(sidebar, main, sizing_mode="stretch_width")


class BackgroundPanel:
    """Start and cancel buttons, a progress bar and a result pane for work that runs in a
    thread while the page stays live (the Monte Carlo and the design search).

    Parameters
    ----------
    prefix : the CSS classes' middle part (``mc`` gives ``cr-mc-start``, ``cr-mc-cancel``,
        ``cr-mc-progress``, ``cr-mc-result``).
    label : the start button's text.
    start : called when the start button is clicked.
    """

    def __init__(self, prefix: str, label: str, start: Callable[[], None]) -> None:
        self.start = pn.widgets.Button(name=label, css_classes=[f"cr-{prefix}-start"])
        self.cancel = pn.widgets.Button(
            name="cancel", disabled=True, css_classes=[f"cr-{prefix}-cancel"]
        )
        self.progress = pn.indicators.Progress(
            value=0, max=100, width=300, css_classes=[f"cr-{prefix}-progress"]
        )
        self.result = pn.pane.HTML("", css_classes=[f"cr-{prefix}-result"])
        self.cancelled = threading.Event()
        self.worker: threading.Thread | None = None
        self.name = prefix
        self.start.on_click(lambda _: start())
        self.cancel.on_click(lambda _: self.cancelled.set())

    def busy(self) -> bool:
        """Whether the work of the last start still runs."""
        return self.worker is not None and self.worker.is_alive()

    def run(
        self,
        later: Callable[..., None],
        message: str,
        work: Callable[[Callable[[int, int], None], Callable[[], bool]], Any],
        done: Callable[[Any, str], None],
    ) -> None:
        """Run ``work(progress, cancelled)`` in a thread, showing ``message`` until it ends;
        then ``done(outcome, "")`` in the page's tick, or ``done(None, "error: ...")`` for a
        :class:`CargorideError`. ``later`` schedules a call in the page's next tick."""
        self.cancelled.clear()
        self.start.disabled, self.cancel.disabled = True, False
        self.progress.value = 0
        self.result.object = message

        def target() -> None:
            try:
                outcome = work(lambda n, total: later(self._show, n, total), self.cancelled.is_set)
            except CargorideError as error:
                later(self._finish, done, None, f"error: {html.escape(str(error))}")
                return
            later(self._finish, done, outcome, "")

        self.worker = threading.Thread(target=target, daemon=True, name=f"dashboard-{self.name}")
        self.worker.start()

    def _show(self, done: int, total: int) -> None:
        self.progress.value = int(100 * done / total)

    def _finish(self, done: Callable[[Any, str], None], outcome: Any, message: str) -> None:
        self.start.disabled, self.cancel.disabled = False, True
        done(outcome, message)


def _title(source: str) -> str:
    return f"**cargoride dashboard** - {html.escape(source)}"


def _message(error: BaseException) -> str:
    """An error as ``cargoride run`` prints it (``error: <file>: <field> = ...``), as HTML."""
    return f'<span class="cr-message">error: {html.escape(str(error))}</span>'


def envelope(
    time: np.ndarray, values: np.ndarray, points: int = HISTORY_POINTS
) -> tuple[np.ndarray, np.ndarray]:
    """A time history thinned for display: the minimum and the maximum of each of
    ``points / 2`` equal runs of samples, in time order, so that every peak stays visible.

    Parameters
    ----------
    time : (n,) sample times. [s]
    values : (lines, n) the histories.
    points : at most this many points per line are kept. [-]

    Returns
    -------
    (time, values), each (lines, m) with m <= ``points``: every line its own sample times;
    unchanged (``time`` broadcast) if there are no more than ``points`` samples.
    """
    n = time.size
    runs = points // 2
    if n <= points:
        return np.broadcast_to(time, values.shape), values
    size = n // runs
    used = runs * size
    blocks = values[:, :used].reshape(values.shape[0], runs, size)
    low, high = blocks.argmin(axis=2), blocks.argmax(axis=2)
    first, second = np.minimum(low, high), np.maximum(low, high)
    index = np.arange(runs) * size
    picks = np.stack([index + first, index + second], axis=2).reshape(values.shape[0], -1)
    return time[picks], np.take_along_axis(values, picks, axis=1)


def _table_html(ev: Evaluation, title: str) -> str:
    """The per-item cargo table (the CLI's columns and formats) as HTML; every cell carries its
    item, axis and variable as data attributes."""
    heads, rows = cargo_rows(ev.cargo, printed=True)
    head = "".join(f"<th>{h} [{u}]</th>" if u else f"<th>{h}</th>" for _, h, u in heads)
    body = []
    for row in rows:
        item, axis, *cells = row
        tds = "".join(
            f'<td data-item="{item}" data-axis="{axis}" data-var="{name}">{html.escape(cell)}</td>'
            for (name, _, _), cell in zip(heads, cells, strict=True)
        )
        body.append(f"<tr><td>{html.escape(item)}</td><td>{axis}</td>{tds}</tr>")
    profile = ev.cargo.attrs.get("profile")
    caption = f"{title}" + (f"; profile {html.escape(profile)}" if profile else "")
    return (
        f'<table class="cr-cargo" style="font-size:9pt"><caption>{caption}</caption>'
        f"<tr><th>item</th><th>axis</th>{head}</tr>{''.join(body)}</table>"
    )
