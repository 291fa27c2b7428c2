"""The native board: the user's own MSP430F149 C firmware, built for the host against a
register shim and run lock-step behind the io protocol (docs/native-board.md)."""
