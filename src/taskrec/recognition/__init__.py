"""Recognition (section III of the paper): candidates and their features, fits, the selection loop
over null-space projections, priorities, the result and its replay.

The pipeline is :func:`taskrec.recognition.pipeline.recognize`."""
