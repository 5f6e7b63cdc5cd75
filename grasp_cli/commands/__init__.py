"""One module per command, each the whole work of its command (``cli`` only parses options):
``plan``, ``score``, ``verify``, ``show``, ``batch``, ``hand``, ``init``, ``schema``, ``validate``;
``session`` holds what they share (the input loader, the output folder, logging, errors,
interruptions)."""
