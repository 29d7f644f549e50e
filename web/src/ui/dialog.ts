/** A modal confirmation for actions that move boats or stop a show: nothing happens until it is accepted. */

import { h } from "./dom";

export function confirmAction(title: string, detail: string, confirmLabel = "Confirm"): Promise<boolean> {
  return new Promise((resolve) => {
    const yes = h("button", { class: "danger", "data-testid": "confirm-yes", text: confirmLabel });
    const no = h("button", { "data-testid": "confirm-no", text: "Cancel" });
    const dialog = h(
      "dialog",
      { class: "confirm", "data-testid": "confirm" },
      h("h3", { text: title }),
      h("p", { text: detail }),
      h("div", { class: "row" }, no, yes),
    );
    const done = (v: boolean): void => {
      dialog.close();
      dialog.remove();
      resolve(v);
    };
    yes.onclick = () => done(true);
    no.onclick = () => done(false);
    dialog.addEventListener("cancel", () => done(false));
    document.body.append(dialog);
    dialog.showModal();
    no.focus();
  });
}

export function toast(message: string, kind: "info" | "error" = "info"): void {
  const el = h("div", { class: `toast ${kind}`, role: "status", text: message });
  document.body.append(el);
  setTimeout(() => el.remove(), kind === "error" ? 8000 : 3500);
}
