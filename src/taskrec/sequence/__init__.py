"""Sequences of stacks (section V.B of the paper): a long motion cut where its stack changes.

* Batch segmentation, :func:`taskrec.sequence.segmentation.segment`: candidate switches
  (``switches``), each piece's stack and the control-law break test (``law_break``) run by
  ``segmenter``, stacks compared by ``instances``; the result in ``segments``, the settings in
  ``settings``.
* The streaming recognizer, :class:`taskrec.sequence.stream.Recognizer`: the same decisions on a
  bounded buffer (``stream_buffer``, ``stream_scan``, ``stream_dropped``), its events
  (``stream_events``) and a CSV stream's samples (``stream_input``).
* Transitions between stacks, :class:`taskrec.sequence.transitions.TransitionModel`: an HMM over
  the segments' descriptors (``descriptors``), estimated by ``training``, decoded by ``hmm``
  (hmmlearn, optional), scored against ground truth by ``alignment``.
"""
