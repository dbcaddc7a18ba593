import { defineConfig } from "vite";

// The server serves the build from <build>/web; `npm run dev` proxies the API
// to a wetexplorer running on :8080.
export default defineConfig({
  base: "./",
  build: { target: "es2020", sourcemap: false, chunkSizeWarningLimit: 200 },
  server: {
    proxy: {
      "/api": { target: "http://127.0.0.1:8080", ws: true },
      "/healthz": "http://127.0.0.1:8080",
    },
  },
});
