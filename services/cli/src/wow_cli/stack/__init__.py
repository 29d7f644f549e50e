"""The embedded shore stack behind ``wow up``."""
