// Studio shell: shows which shore services answer through the gateway.
const SERVICES = ["audio", "planner", "showstore", "telemetry", "operator"] as const;

async function readiness(service: string): Promise<string> {
  try {
    const res = await fetch(`/api/${service}/readyz`);
    return res.ok ? "ready" : `not ready (${res.status})`;
  } catch {
    return "unreachable";
  }
}

async function render(): Promise<void> {
  const list = document.querySelector<HTMLUListElement>("#services");
  if (!list) return;
  for (const service of SERVICES) {
    const item = document.createElement("li");
    item.dataset["service"] = service;
    item.textContent = `${service}: ${await readiness(service)}`;
    list.appendChild(item);
  }
}

void render();
