"""What the modal operators share: a timer that polls the generator, progress in the status bar, a
status-bar hint, and redrawing the areas whose panels show the progress."""

POLL_S = 0.05  # how often a modal operator looks at the generator


def begin(operator, context, status: str) -> None:
    """Start polling for `operator` (its timer in operator._timer) with progress and a status hint."""
    wm = context.window_manager
    wm.progress_begin(0, 100)
    operator._timer = wm.event_timer_add(POLL_S, window=context.window)
    wm.modal_handler_add(operator)
    context.workspace.status_text_set(status)


def progress(context, fraction: float) -> None:
    context.window_manager.progress_update(int(100 * fraction))
    redraw(context)


def end(operator, context) -> None:
    """Undo begin(): the timer, the progress and the status hint go; the panels redraw."""
    wm = context.window_manager
    wm.event_timer_remove(operator._timer)
    wm.progress_end()
    if context.workspace is not None:
        context.workspace.status_text_set(None)
    redraw(context)


def redraw(context) -> None:
    for area in getattr(context.screen, "areas", ()):
        if area.type in {"VIEW_3D", "PROPERTIES"}:
            area.tag_redraw()
