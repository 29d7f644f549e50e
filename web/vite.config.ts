import { defineConfig } from "vite";

// The dev server proxies /api to a running `wow up` gateway, so the Studio talks to one origin.
export default defineConfig({
  server: { proxy: { "/api": process.env.WOW_GATEWAY ?? "http://127.0.0.1:8700" } },
  build: { outDir: "dist", sourcemap: true, chunkSizeWarningLimit: 1500 },
});
