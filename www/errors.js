// The app's error types.

/** A startup failure, with `kind` = 'wasm' | 'webgl' and a plain-words message. */
export class StartupError extends Error {
  constructor(kind, message, cause) {
    super(message, { cause });
    this.name = 'StartupError';
    this.kind = kind;
  }
}

/** The Rust code panicked: the module is dead, the page has to be reloaded. */
export class PanicError extends Error {
  constructor(message) {
    super(`The grasp engine crashed (${message}). Reload the page to start again.`);
    this.name = 'PanicError';
  }
}

/** The message of anything thrown. */
export function messageOf(e) {
  return e instanceof Error ? e.message : String(e);
}
