/** Undo and redo over immutable documents. Each entry is a whole document (they share structure), so every
 *  edit is undoable the same way and an undo can never leave a half-applied change. A drag pushes many
 *  states with one coalescing key and undoes as one step. */

export interface Entry<T> {
  readonly state: T;
  readonly label: string;
  readonly key: string | null;
}

export class History<T> {
  private past: Entry<T>[] = [];
  private future: Entry<T>[] = [];
  private current: Entry<T>;

  constructor(
    initial: T,
    private readonly limit = 500,
  ) {
    this.current = { state: initial, label: "open", key: null };
  }

  get state(): T {
    return this.current.state;
  }

  get canUndo(): boolean {
    return this.past.length > 0;
  }

  get canRedo(): boolean {
    return this.future.length > 0;
  }

  get undoLabel(): string | null {
    return this.past.length ? this.current.label : null;
  }

  /** Record a new state. Successive pushes with the same non-null key replace each other (one drag = one
   *  undo step). */
  push(state: T, label: string, key: string | null = null): void {
    if (state === this.current.state) return;
    const coalesce = key !== null && this.current.key === key && this.past.length > 0;
    if (!coalesce) {
      this.past.push(this.current);
      if (this.past.length > this.limit) this.past.shift();
    }
    this.current = { state, label, key };
    this.future = [];
  }

  /** Close the running coalesced step, so the next push with the same key starts a new one. */
  seal(): void {
    this.current = { ...this.current, key: null };
  }

  undo(): T | null {
    return this.step(this.past, this.future);
  }

  redo(): T | null {
    return this.step(this.future, this.past);
  }

  /** Move the present onto `to` and take the newest entry of `from` as the present. */
  private step(from: Entry<T>[], to: Entry<T>[]): T | null {
    const next = from.pop();
    if (!next) return null;
    to.push({ ...this.current, key: null });
    this.current = next;
    return next.state;
  }

  /** Replace the present without an undo step (e.g. the server's copy after a conflict was resolved). */
  reset(state: T): void {
    this.past = [];
    this.future = [];
    this.current = { state, label: "open", key: null };
  }
}
