"""The thesis's figures, drawn from live runs (``coachbot figures``, and ``--plot`` on studies and benchmarks).

- :mod:`coachbot.figures.charts`: a figure as data. Each ``fig_*`` function turns the result of a
  study, benchmark or evaluation (the dict its ``--json`` prints) into a *figure spec*: id, title
  with the thesis's figure number, the thesis's reference values, a caption saying which results
  are inputs of the participant model, and panels (bars or lines, axes with units, series with
  error bars, reference marks). No numbers are typed in: every plotted value comes from the result.
- :mod:`coachbot.figures.run`: runs the bench and study code for each figure (``quick``: small sizes).
- :mod:`coachbot.figures.draw`: a spec as an SVG with matplotlib's Agg backend, or in the terminal
  with plotext; both are imported only when drawing.
"""
