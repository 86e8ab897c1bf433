"""The process a command runs in: what a user sees (``console``), dependencies' start-up noise
(``noise``), the compilation cache, BLAS threads, rendering, child processes, and the one
wrapper every entry point's errors and exit codes go through (``entry``)."""
