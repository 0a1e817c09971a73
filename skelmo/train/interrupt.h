#pragma once
// Ctrl-C during training: the first SIGINT (or SIGTERM) asks the loop to finish its step, save a
// checkpoint and return; a second one exits at once (status 130). torch-free.

namespace skelmo::train {

// Installs the handlers (idempotent).
void install_interrupt_handler();
// True once a first signal arrived.
bool interrupt_requested();
// Sets or clears the request (tests, and the handler itself).
void request_interrupt(bool requested = true);

}  // namespace skelmo::train
