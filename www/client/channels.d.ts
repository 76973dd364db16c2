// What the client modules take from their realm besides the language: message channels, which the browsers' main
// thread and workers and Node (since 15) all have. The dom and webworker libraries declare them in full.
declare class MessagePort {
  postMessage(message: unknown, transfer?: unknown[]): void;
  close(): void;
}
declare class MessageChannel {
  readonly port1: MessagePort;
  readonly port2: MessagePort;
}
