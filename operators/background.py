"""A core job (a bake, a check) in a thread: progress in the status bar, Esc cancels.

The thread sees only a plain dict, never the operator: Blender frees an operator's
StructRNA when its modal ends, and a thread that wrote to it then raised ReferenceError.
The core calls ``progress(fraction)`` now and then; raising ``navcell.Cancelled`` from it
ends the job there.
"""

import threading

from ..navcell.check import Cancelled

# the longest Esc waits for the job to reach its next progress call; a job slower to get
# there ends there all the same, unseen (it writes only to its own dict)
JOIN_SECONDS = 2.0


class BackgroundJob:
    """Mixin for modal operators: ``start_job(context, text, work)`` runs
    ``work(progress)`` in a thread; the operator's ``job_done(context, result)`` gets what
    it returned, on the main thread."""

    def start_job(self, context, text, work):
        state = {"fraction": 0.0, "cancel": False}

        def progress(fraction):
            state["fraction"] = fraction
            if state["cancel"]:
                raise Cancelled()

        def run():
            try:
                state["result"] = work(progress)
            except Cancelled:
                state["cancelled"] = True
            except Exception as exc:  # reported from the main thread
                state["error"] = exc

        self._job = state
        self._job_text = text
        self._thread = threading.Thread(target=run, daemon=True)
        self._thread.start()
        wm = context.window_manager
        wm.progress_begin(0, 100)
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.modal_handler_add(self)
        self._show_progress(context)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        if event.type == "ESC" and event.value == "PRESS":
            self._job["cancel"] = True
            self._thread.join(JOIN_SECONDS)
            self._end(context)
            self.report({"WARNING"}, self.cancelled_text)
            return {"CANCELLED"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        if self._thread.is_alive():
            self._show_progress(context)
            return {"RUNNING_MODAL"}
        self._end(context)
        state = self._job
        if "error" in state:
            self.report({"ERROR"}, f"{self.bl_label}: {state['error']}")
            return {"CANCELLED"}
        return self.job_done(context, state["result"])

    def _show_progress(self, context):
        percent = int(100 * self._job["fraction"])
        context.window_manager.progress_update(min(99, percent))
        context.workspace.status_text_set(f"{self._job_text}: {percent}% (Esc to cancel)")

    def _end(self, context):
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        context.workspace.status_text_set(None)
