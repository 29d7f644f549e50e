"""The offline audio pipeline: pure functions from samples to features. No I/O beyond decoding."""
